#include "app/sweep/card.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <span>

#include "app/common/progress.hpp"
#include "app/services/provenance.hpp"
#include "app/services/rehearsal.hpp"
#include "app/services/report_data.hpp"
#include "app/sweep/console_work.hpp"
#include "app/sweep/experiment.hpp"
#include "db/frame_checksum.hpp"
#include "drivers/sim/sim_operator.hpp"
#include "engine/nn/trainer.hpp"
#include "engine/trial_runner.hpp"
#include "reports/format.hpp"

namespace bc::app {
namespace {

std::string Utc(std::int64_t ms) { return ms > 0 ? UtcTime(ms) : std::string(); }

template <typename T, typename F>
std::string Joined(const std::vector<T>& v, F&& text) {
  std::string out;
  for (const T& x : v) out += (out.empty() ? "" : ",") + text(x);
  return out;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// The command line that reruns the experiment from its stored config.
std::string ReproduceCommand(const ExperimentConfig& c) {
  return std::string("bcstation experiment ") +
         (c.driver == kRehearsalDriver ? "--arm rehearsal" : "--sim") + " --counts " +
         Joined(c.counts, [](int n) { return std::to_string(n); }) + " --reps " +
         Joined(c.reps, [](ActionRep r) { return std::string(ToString(r)); }) + " --seeds " +
         Joined(c.seeds, [](std::uint64_t s) { return std::to_string(s); }) + " --trials " +
         std::to_string(c.trials) + " --offsets " + Joined(c.offsets, Number) + " --gen-trials " +
         std::to_string(c.gen_trials) + " --pool " + std::to_string(c.pool) + " --pool-seed " +
         std::to_string(c.pool_seed) + " --epochs " + std::to_string(c.epochs) + " --patience " +
         std::to_string(c.patience) + " --min-steps " + std::to_string(c.min_steps) + " --bench " +
         c.bench.Id() + " --operator " + sim::SimOperatorName(c.sim_operator);
}

/// A rehearsal demo's driver calibration, from its config JSON: "rehearsal, calibration HASH".
std::string RehearsalCalibration(const std::string& config) {
  try {
    const nlohmann::json j = nlohmann::json::parse(config);
    return "rehearsal (simulated SSC-32U), calibration " +
           j.at("rehearsal").at("calibration").get<std::string>();
  } catch (const nlohmann::json::exception&) {
    return "rehearsal (simulated SSC-32U), calibration not stored";
  }
}

std::string Hex64(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string StatusName(DemoStatus s) { return std::string(ToString(s)); }

}  // namespace

reports::CardData LoadCardData(const db::Store& store, std::int64_t id) {
  const ExperimentRecord e = store.GetExperiment(id);
  reports::CardData c;
  c.console = IsConsoleWork(e);
  c.experiment_id = id;
  c.name = e.name;
  c.status = e.status;
  c.created_utc = Utc(e.created_ms);
  c.finished_utc = Utc(e.finished_ms);
  c.software = CodeVersion();

  // The counted models: each cell's one. The rest of the experiment's were
  // superseded by a retrain in their cell.
  std::set<std::int64_t> counted;
  for (const db::ExperimentCell& cell : store.ListExperimentCells(id)) {
    if (cell.model_id) counted.insert(*cell.model_id);
  }
  std::vector<ModelRecord> models;
  for (ModelRecord& m : store.ListModels()) {
    if (m.experiment_id == id) models.push_back(std::move(m));
  }
  if (counted.empty()) {  // stored before cells: every model counts
    for (const ModelRecord& m : models) counted.insert(m.id);
  }

  std::set<std::int64_t> pool;
  std::string main_bench;
  std::string driver = "sim";  ///< a sweep's; the console's work is the simulator's unless told
  if (c.console) {
    // Console work has no fixed pool: its demos are the ones its models were split from.
    for (const ModelRecord& m : models) {
      if (counted.count(m.id) == 0) continue;
      for (const auto* part : {&m.train_demo_ids, &m.val_demo_ids, &m.test_demo_ids}) {
        pool.insert(part->begin(), part->end());
      }
    }
    std::set<std::string> pool_benches;
    for (const std::int64_t d : pool) {
      const std::string b = store.GetDemo(d).bench;
      pool_benches.insert(b.empty() ? "randomised" : b);
    }
    if (pool_benches.size() == 1) main_bench = *pool_benches.begin();
    c.reproduce = "none: the console's work, chosen by hand (see below)";
    c.min_steps = -1;  // the console's choice, not stored with the model
  } else {
    const ExperimentConfig config = ExperimentConfig::FromJson(e.config_json);
    pool.insert(config.demo_ids.begin(), config.demo_ids.end());
    main_bench = config.bench.Id();
    driver = config.driver;
    c.reproduce = ReproduceCommand(config);
    c.min_steps = config.min_steps;
  }
  if (!main_bench.empty()) {
    if (const auto bench = store.BenchJson(main_bench)) {
      c.bench_json = nlohmann::json::parse(*bench).dump(2);  // stored by this station: valid
    }
  }

  std::set<std::string> benches, calibrations;
  if (!main_bench.empty()) benches.insert(main_bench);
  std::map<std::string, int> recorded;  // "driver sim, bench bench:1" -> demos of the pool
  std::map<sim::SimOperator, std::vector<std::uint64_t>> operator_seeds;
  for (const DemoInfo& d : store.ListDemos()) {
    const std::string bench = d.bench.empty() ? "randomised" : d.bench;
    const bool in_pool = pool.count(d.id) > 0;
    if (!in_pool && (d.driver != driver || bench != main_bench || d.imported)) continue;
    if (d.excluded) {
      c.exclusions.push_back("demo " + std::to_string(d.id) + " (" + d.placement + ", " +
                             StatusName(d.status) + (in_pool ? ", in the pool" : "") +
                             "): excluded " + Utc(d.excluded->at_ms) + ": " + d.excluded->reason);
    }
    if (in_pool) {
      benches.insert(bench);
      if (d.driver == kRehearsalDriver) {
        // The simulated board's servos behind the real driver: the driver's calibration.
        calibrations.insert(RehearsalCalibration(d.config));
      } else if (d.driver != "sim") {
        calibrations.insert(d.config);
      }
      if (d.imported) {
        // The notes begin with what the importer wrote: the file and its demo.
        c.pool_sources.push_back("demo " + std::to_string(d.id) + ": " +
                                 d.notes.substr(0, d.notes.find(';')));
        c.pool_imported = true;
      } else {
        ++recorded["driver " + d.driver + ", bench " + bench];
        if (const auto op = sim::SimOperatorOfDemo(d)) operator_seeds[*op].push_back(d.seed);
      }
    }
    (in_pool ? c.pool_counts : c.other_counts).push_back({d.placement, StatusName(d.status), 1});
  }
  c.pool = static_cast<int>(pool.size());
  for (const auto& [op, seeds] : operator_seeds) {
    c.operators.push_back(sim::SummariseOperators(op, seeds));
  }
  std::vector<std::string> sources;
  for (const auto& [where, n] : recorded) {
    sources.push_back(std::to_string(n) + " recorded by this station (" + where + ")");
  }
  c.pool_sources.insert(c.pool_sources.begin(), sources.begin(), sources.end());
  c.calibration =
      calibrations.empty()
          ? "none: simulated arm (the simulator's geometry and "
            "servo model are stored with every demo)"
          : (driver == kRehearsalDriver ? "" : "hashes ") +
                Joined(std::vector<std::string>(calibrations.begin(), calibrations.end()),
                       [](const std::string& s) { return s; });

  std::set<std::string> versions;
  int widest = -1;
  for (const ModelRecord& m : models) {
    if (counted.count(m.id) == 0) {
      c.superseded.push_back(
          "model " + std::to_string(m.id) + " (" + std::string(ToString(m.rep)) + ", " +
          std::to_string(m.train_demo_ids.size()) + " demos, seed " + std::to_string(m.hyper.seed) +
          ", " + std::to_string(m.hyper.epochs) + " epochs): superseded" +
          (m.superseded_by ? " by model " + std::to_string(*m.superseded_by) : std::string()));
      continue;
    }
    const ModelRecord full = store.GetModel(m.id);
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(full.weights.data());
    c.models.push_back(
        {full.id, full.rep, static_cast<int>(full.train_demo_ids.size()), full.hyper.seed,
         full.best_epoch, static_cast<int>(full.curve.size()), StillImproving(full),
         full.train_mse.overall, full.val_mse.overall, full.test_mse.overall,
         Hex64(db::FrameChecksum(std::span(bytes, full.weights.size() * sizeof(float)))),
         full.code_version});
    versions.insert(full.code_version);
    if (static_cast<int>(full.train_demo_ids.size()) > widest) {
      widest = static_cast<int>(full.train_demo_ids.size());
      c.split_seed = full.split_seed;
      c.split_val = static_cast<int>(full.val_demo_ids.size());
      c.split_test = static_cast<int>(full.test_demo_ids.size());
      c.hyper = full.hyper;
    }
  }
  c.model_code_versions.assign(versions.begin(), versions.end());
  c.split_train = c.pool - c.split_val - c.split_test;

  for (const TrialInfo& t : store.ListTrials(id)) {
    if (counted.count(t.model_id) == 0) {
      ++c.superseded_trials;
      continue;
    }
    ++c.trials.total;
    switch (t.outcome) {
      case TrialOutcome::kSuccess:
        ++c.trials.success;
        break;
      case TrialOutcome::kFailure:
        ++c.trials.failure;
        break;
      case TrialOutcome::kAborted:
        ++c.trials.aborted;
        break;
      case TrialOutcome::kEstopped:
        ++c.trials.estopped;
        break;
      case TrialOutcome::kRunning:
        ++c.trials.running;
        break;
    }
    if (IsScored(t.outcome)) {
      (std::abs(t.offset) >= 1.0 ? c.trials.demonstrated : c.trials.intermediate) += 1;
    }
    if (!t.bench.empty()) benches.insert(t.bench);
  }
  c.trial_steps = TrialOptions{}.steps;
  c.max_step = kAl5dLimits.max_step;
  c.benches.assign(benches.begin(), benches.end());
  const reports::ReportData data = LoadReportData(store, id);
  c.rules = reports::RulesOf(data);
  c.results_markdown =
      reports::RenderReport(data, reports::Format::kMarkdown, reports::Section::kAll);
  return c;
}

}  // namespace bc::app
