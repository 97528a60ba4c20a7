#include "app/sweep/card.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <span>

#include "app/common/progress.hpp"
#include "app/services/provenance.hpp"
#include "app/services/report_data.hpp"
#include "app/sweep/experiment.hpp"
#include "db/frame_checksum.hpp"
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
  return "bcstation experiment --sim --counts " +
         Joined(c.counts, [](int n) { return std::to_string(n); }) + " --reps " +
         Joined(c.reps, [](ActionRep r) { return std::string(ToString(r)); }) + " --seeds " +
         Joined(c.seeds, [](std::uint64_t s) { return std::to_string(s); }) + " --trials " +
         std::to_string(c.trials) + " --offsets " + Joined(c.offsets, Number) + " --gen-trials " +
         std::to_string(c.gen_trials) + " --pool " + std::to_string(c.pool) + " --pool-seed " +
         std::to_string(c.pool_seed) + " --epochs " + std::to_string(c.epochs) + " --min-steps " +
         std::to_string(c.min_steps) + " --bench " + c.bench.Id();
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
  const ExperimentConfig config = ExperimentConfig::FromJson(e.config_json);
  reports::CardData c;
  c.experiment_id = id;
  c.name = e.name;
  c.status = e.status;
  c.created_utc = Utc(e.created_ms);
  c.finished_utc = Utc(e.finished_ms);
  c.reproduce = ReproduceCommand(config);
  c.software = CodeVersion();
  if (const auto bench = store.BenchJson(config.bench.Id())) {
    c.bench_json = nlohmann::json::parse(*bench).dump(2);  // stored by this station: valid
  }

  const std::set<std::int64_t> pool(config.demo_ids.begin(), config.demo_ids.end());
  std::set<std::string> benches{config.bench.Id()}, calibrations;
  std::map<std::string, int> recorded;  // "driver sim, bench bench:1" -> demos of the pool
  for (const DemoInfo& d : store.ListDemos()) {
    const std::string bench = d.bench.empty() ? "randomised" : d.bench;
    const bool in_pool = pool.count(d.id) > 0;
    if (!in_pool && (d.driver != "sim" || bench != config.bench.Id() || d.imported)) continue;
    if (in_pool) {
      benches.insert(bench);
      if (d.driver != "sim") calibrations.insert(d.config);
      if (d.imported) {
        // The notes begin with what the importer wrote: the file and its demo.
        c.pool_sources.push_back("demo " + std::to_string(d.id) + ": " +
                                 d.notes.substr(0, d.notes.find(';')));
        c.pool_imported = true;
      } else {
        ++recorded["driver " + d.driver + ", bench " + bench];
      }
    }
    (in_pool ? c.pool_counts : c.other_counts).push_back({d.placement, StatusName(d.status), 1});
  }
  c.pool = static_cast<int>(pool.size());
  std::vector<std::string> sources;
  for (const auto& [where, n] : recorded) {
    sources.push_back(std::to_string(n) + " recorded by this station (" + where + ")");
  }
  c.pool_sources.insert(c.pool_sources.begin(), sources.begin(), sources.end());
  c.calibration =
      calibrations.empty()
          ? "none: simulated arm (the simulator's geometry and "
            "servo model are stored with every demo)"
          : "hashes " + Joined(std::vector<std::string>(calibrations.begin(), calibrations.end()),
                               [](const std::string& s) { return s; });

  std::set<std::string> versions;
  int widest = -1;
  for (const ModelRecord& m : store.ListModels()) {
    if (m.experiment_id != id) continue;
    const ModelRecord full = store.GetModel(m.id);
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(full.weights.data());
    c.models.push_back(
        {full.id, full.rep, static_cast<int>(full.train_demo_ids.size()), full.hyper.seed,
         full.best_epoch, full.hyper.epochs, full.train_mse.overall, full.val_mse.overall,
         full.test_mse.overall,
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
  c.min_steps = config.min_steps;

  for (const TrialInfo& t : store.ListTrials(id)) {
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
  c.benches.assign(benches.begin(), benches.end());
  c.results_markdown = reports::RenderReport(LoadReportData(store, id), reports::Format::kMarkdown,
                                             reports::Section::kAll);
  return c;
}

}  // namespace bc::app
