#include "app/experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "app/bench_choice.hpp"
#include "app/cli.hpp"
#include "app/progress.hpp"
#include "app/services.hpp"
#include "db/cell_claim.hpp"
#include "engine/recorder.hpp"

namespace bc::app {
namespace {

constexpr std::uint64_t kTrialSalt = 0x5452494131ull;  // scene seeds of the trials
constexpr std::uint64_t kPoolSalt = 0x504f4f4cull;     // seeds of new pool demos
constexpr int kApproxWindowsPerDemo = 45;              // for the ETA only

/// A trial that needs no rerun: scored (an aborted or e-stopped one is run again).
bool Finished(const TrialInfo& t) { return IsScored(t.outcome); }

/// Work units for the ETA: Adam steps of training plus trials (a trial of 100
/// policy steps costs about what one training step does).
double TrainUnits(const ExperimentConfig& c, int count) {
  const double steps_per_epoch = std::ceil(count * kApproxWindowsPerDemo / 32.0);
  return std::max<double>(c.min_steps, c.epochs * steps_per_epoch);
}
double TrialUnits(const ExperimentConfig& c) {
  return c.trials + static_cast<double>(c.offsets.size()) * c.gen_trials;
}

/// Trial scenes of a cell: the same for every cell, so delta and position
/// models (and every demo count) face the same plants.
struct TrialPlanItem {
  double offset;
  std::uint64_t seed;
};
std::vector<TrialPlanItem> TrialPlan(const ExperimentConfig& c, std::uint64_t model_seed) {
  std::vector<TrialPlanItem> plan;
  const std::uint64_t base = DeriveSeed(c.pool_seed ^ kTrialSalt, model_seed);
  for (int k = 0; k < c.trials; ++k) {
    plan.push_back({k % 2 == 0 ? -1.0 : 1.0, DeriveSeed(base, static_cast<std::uint64_t>(k))});
  }
  for (std::size_t j = 0; j < c.offsets.size(); ++j) {
    for (int g = 0; g < c.gen_trials; ++g) {
      plan.push_back({c.offsets[j], DeriveSeed(base, 100000 + 1000 * j + g)});
    }
  }
  return plan;
}

/// Fixes the experiment's demo pool: reuses the store's complete sim demos at
/// the demonstrated placements on the experiment's bench, balanced, and
/// records the missing ones there. A demo that names no bench ran on the
/// randomised scenes (as BenchOfModel reads it).
std::vector<std::int64_t> BuildPool(db::Store& store, const ExperimentConfig& c,
                                    const std::atomic<bool>* stop) {
  const sim::Bench bench = ParseBench(c.bench);
  const std::string randomised = sim::Bench::Randomised().Id();
  const int want_each = c.pool / 2;
  std::vector<std::int64_t> left, right;
  for (const DemoInfo& d : store.ListDemos()) {
    if (d.status != DemoStatus::kComplete || d.driver != "sim") continue;
    if ((d.bench.empty() ? randomised : d.bench) != bench.Id()) continue;  // never mix benches
    if (d.offset <= -1.0 && static_cast<int>(left.size()) < want_each) left.push_back(d.id);
    if (d.offset >= 1.0 && static_cast<int>(right.size()) < c.pool - want_each) {
      right.push_back(d.id);
    }
  }
  const std::uint64_t base = DeriveSeed(c.pool_seed ^ kPoolSalt, store.ListDemos().size());
  auto top_up = [&](std::vector<std::int64_t>& ids, int want, const char* placement,
                    std::uint64_t salt) {
    // A scripted demo that ends cut short is not usable; record until enough are complete.
    for (int attempt = 0; static_cast<int>(ids.size()) < want && attempt < 3; ++attempt) {
      const int missing = want - static_cast<int>(ids.size());
      const auto demos = CollectSimDemos(store, missing, PlacementPlan(placement),
                                         DeriveSeed(base, salt + attempt), {}, stop, bench);
      for (const DemoInfo& d : demos) {
        if (d.status == DemoStatus::kComplete) ids.push_back(d.id);
      }
      if (stop != nullptr && stop->load()) return;
    }
  };
  top_up(left, want_each, "left", 1);
  top_up(right, c.pool - want_each, "right", 2);
  std::vector<std::int64_t> pool = left;
  pool.insert(pool.end(), right.begin(), right.end());
  std::sort(pool.begin(), pool.end());
  return pool;
}

/// The sweep's plan: one cell per (seed, demo count, representation), in
/// that nesting order, numbered from 1.
std::vector<db::ExperimentCell> PlanCells(const ExperimentConfig& c) {
  std::vector<db::ExperimentCell> cells;
  for (std::uint64_t seed : c.seeds) {
    for (int count : c.counts) {
      for (ActionRep rep : c.reps) {
        db::ExperimentCell& cell = cells.emplace_back();
        cell.number = static_cast<int>(cells.size());
        cell.demo_count = count;
        cell.rep = rep;
        cell.seed = seed;
      }
    }
  }
  return cells;
}

/// An experiment started before cells were stored (schema 1) gets its cells
/// now; each adopts the oldest model already trained for it, so a resume
/// keeps finished work and a cell trained twice by the old code counts once.
void AdoptCells(db::Store& store, const ExperimentConfig& c, std::int64_t experiment_id) {
  std::vector<db::ExperimentCell> cells = PlanCells(c);
  for (const ModelRecord& m : store.ListModels()) {  // by id: the oldest first
    if (m.experiment_id != experiment_id) continue;
    for (db::ExperimentCell& cell : cells) {
      if (!cell.model_id && m.rep == cell.rep && m.hyper.seed == cell.seed &&
          static_cast<int>(m.train_demo_ids.size()) == cell.demo_count) {
        cell.model_id = m.id;
        break;
      }
    }
  }
  store.AddExperimentCells(experiment_id, cells);
}

}  // namespace

ExperimentConfig ExperimentConfig::Quick() {
  ExperimentConfig c;
  c.counts = {2, 4};
  c.trials = 2;
  c.offsets = {0.5};
  c.gen_trials = 1;
  c.pool = 12;
  c.epochs = 5;
  c.min_steps = 100;
  return c;
}

std::string ExperimentConfig::ToJson() const {
  nlohmann::json j;
  j["counts"] = counts;
  std::vector<std::string> rep_names;
  for (ActionRep r : reps) rep_names.emplace_back(ToString(r));
  j["reps"] = rep_names;
  j["seeds"] = seeds;
  j["trials"] = trials;
  j["offsets"] = offsets;
  j["gen_trials"] = gen_trials;
  j["pool"] = pool;
  j["pool_seed"] = pool_seed;
  j["epochs"] = epochs;
  j["min_steps"] = min_steps;
  j["demo_ids"] = demo_ids;
  j["bench"] = bench;
  j["driver"] = "sim";
  return j.dump();
}

ExperimentConfig ExperimentConfig::FromJson(const std::string& text) {
  ExperimentConfig c;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    c.counts = j.at("counts").get<std::vector<int>>();
    c.reps.clear();
    for (const std::string& r : j.at("reps").get<std::vector<std::string>>()) {
      const auto rep = ParseActionRep(r);
      if (!rep) throw CliError("stored experiment config: unknown representation '" + r + "'");
      c.reps.push_back(*rep);
    }
    c.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    c.trials = j.at("trials").get<int>();
    c.offsets = j.at("offsets").get<std::vector<double>>();
    c.gen_trials = j.at("gen_trials").get<int>();
    c.pool = j.at("pool").get<int>();
    c.pool_seed = j.at("pool_seed").get<std::uint64_t>();
    c.epochs = j.at("epochs").get<int>();
    c.min_steps = j.at("min_steps").get<int>();
    c.demo_ids = j.at("demo_ids").get<std::vector<std::int64_t>>();
    // Experiments stored before benches were chosen all ran on the randomised scenes.
    c.bench = j.value("bench", sim::Bench::Randomised().Id());
  } catch (const nlohmann::json::exception& e) {
    throw CliError(std::string("stored experiment config is malformed: ") + e.what());
  }
  c.Validate();
  return c;
}

void ExperimentConfig::Validate() const {
  // The same ranges as the command line's checks (app/cli.hpp), for settings
  // built in code or read back from a stored sweep.
  if (counts.empty()) throw CliError("--counts: at least one demo count");
  for (int n : counts) RequireIntIn("--counts", n, 1, kMaxCount, kMaxCountWhy);
  if (reps.empty()) throw CliError("--reps: at least one of delta, position");
  if (seeds.empty()) throw CliError("--seeds: at least one seed");
  RequireIntIn("--trials", trials, 0, kMaxTrials);
  RequireIntIn("--gen-trials", gen_trials, 0, kMaxTrials);
  RequireIntIn("--pool", pool, kMinPool, kMaxDemos, kMaxDemosWhy);
  RequireIntIn("--epochs", epochs, 1, kMaxEpochs);
  RequireIntIn("--min-steps", min_steps, 0, kMaxMinSteps);
  ParseBench(bench);  // throws naming --bench
  for (double o : offsets) {
    if (!(o > -1.0 && o < 1.0)) {
      throw CliError("--offsets: intermediate offsets lie strictly between -1 and 1");
    }
  }
  const int max_count = *std::max_element(counts.begin(), counts.end());
  // SplitDemos keeps max(1, round(N/10)) demos each for val and test.
  const int held_out = 2 * std::max(1, static_cast<int>(std::lround(pool / 10.0)));
  if (pool - held_out < max_count) {
    throw CliError("--pool " + std::to_string(pool) + " leaves " + std::to_string(pool - held_out) +
                   " training demos, fewer than --counts " + std::to_string(max_count) + " needs");
  }
}

void RequireSameBench(const ExperimentConfig& stored, std::int64_t id, const std::string& bench) {
  const std::string asked = ParseBench(bench).Id();
  const std::string own = ParseBench(stored.bench).Id();
  if (asked != own) {
    throw CliError("--bench " + asked + ": experiment " + std::to_string(id) + " runs on " + own +
                   "; resume it on its own bench (leave out --bench)");
  }
}

std::vector<TrialInfo> CountedTrials(const std::vector<TrialInfo>& trials) {
  // Per scene: the newest scored trial, else the newest stopped one (kept so
  // the report lists it as not counted), never a running one.
  const auto rank = [](const TrialInfo& t) { return std::make_pair(IsScored(t.outcome), t.id); };
  std::map<std::tuple<std::int64_t, std::uint64_t, double>, const TrialInfo*> newest;
  for (const TrialInfo& t : trials) {
    if (t.outcome == TrialOutcome::kRunning) continue;
    const auto key = std::make_tuple(t.model_id, t.seed, t.offset);
    auto& slot = newest[key];
    if (slot == nullptr || rank(t) > rank(*slot)) slot = &t;
  }
  std::vector<TrialInfo> out;
  for (const auto& [key, t] : newest) out.push_back(*t);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

namespace {

/// Elapsed time and ETA of one call. Work units: Adam steps of training plus
/// trials (a trial of 100 policy steps costs about what one training step
/// does); the rate comes from units this call did, so cells done by another
/// run or an earlier call only shorten what is left.
class ProgressView {
 public:
  ProgressView(const ExperimentProgressFn& fn, const ExperimentConfig& config)
      : fn_(fn), config_(config), t0_(std::chrono::steady_clock::now()) {}

  ExperimentProgress& p() { return p_; }
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  void Report(const std::string& phase) {
    p_.phase = phase;
    p_.bench = config_.bench;
    p_.elapsed_seconds = Elapsed();
    if (fn_) fn_(p_);
    p_.message.clear();
  }
  /// The sweep's cells as the store has them: the total, and what is done.
  void SetCells(const std::vector<db::ExperimentCell>& cells) {
    total_units_ = 0.0;
    done_units_ = 0.0;
    for (const db::ExperimentCell& c : cells) {
      const double units = TrainUnits(config_, c.demo_count) + TrialUnits(config_);
      total_units_ += units;
      if (c.status == db::CellStatus::kDone) done_units_ += units;
    }
    p_.cells = static_cast<int>(cells.size());
  }
  void StartCell(const db::ExperimentCell& cell) {
    p_.cell = cell.number;
    p_.demo_count = cell.demo_count;
    p_.rep = cell.rep;
    p_.seed = cell.seed;
    p_.trial = 0;
    p_.trials = static_cast<int>(TrialUnits(config_));
  }
  /// `units` of the current cell passed; `seconds` > 0 when this call did them.
  void Passed(double units, double seconds) {
    done_units_ += units;
    if (seconds > 0.0) {
      work_seconds_ += seconds;
      work_units_ += units;
    }
  }
  /// While training: `frac` of `train_units` done in `so_far` seconds.
  void Training(const nn::TrainProgress& tp, double so_far, double train_units) {
    p_.train = tp;
    const double frac = (tp.epoch - 1 + static_cast<double>(tp.batch) / std::max(1, tp.batches)) /
                        std::max(1, tp.epochs);
    // Until this call has finished a unit, extrapolate from this model alone.
    if (work_units_ <= 0.0 && frac > 0.02) {
      p_.eta_seconds =
          so_far / (frac * train_units) * (total_units_ - done_units_ - frac * train_units);
    } else {
      p_.eta_seconds = Eta(frac * train_units);
    }
    Report("train");
  }
  double Eta(double extra_done) const {
    const double units = work_units_ + extra_done;
    if (units <= 0.0) return std::nan("");
    const double rate = (work_seconds_ + 1e-9) / units;
    return rate * std::max(0.0, total_units_ - done_units_ - extra_done);
  }

 private:
  const ExperimentProgressFn& fn_;
  const ExperimentConfig& config_;
  std::chrono::steady_clock::time_point t0_;
  ExperimentProgress p_;
  double total_units_ = 0.0, done_units_ = 0.0;
  double work_seconds_ = 0.0, work_units_ = 0.0;  // units done by this call
};

bool Stopped(const std::atomic<bool>* stop) { return stop != nullptr && stop->load(); }

/// The experiment to work on: the stored one, or a new one with its pool
/// recorded and its cells created.
ExperimentRecord OpenOrCreate(db::Store& store, ExperimentConfig& config,
                              std::optional<std::int64_t> resume_id, ProgressView& view,
                              const std::atomic<bool>* stop) {
  if (resume_id) {
    ExperimentRecord record = store.GetExperiment(*resume_id);
    config = ExperimentConfig::FromJson(record.config_json);
    if (store.ListExperimentCells(record.id).empty()) AdoptCells(store, config, record.id);
    return record;
  }
  config.Validate();
  config.bench = ParseBench(config.bench).Id();  // "1" and "bench:1" are one bench
  view.Report("pool");
  config.demo_ids = BuildPool(store, config, stop);
  if (static_cast<int>(config.demo_ids.size()) < config.pool) {
    throw CliError("could not record a full demo pool (" + std::to_string(config.demo_ids.size()) +
                   " of " + std::to_string(config.pool) + " complete demos)");
  }
  ExperimentRecord record;
  record.name = "sim sweep";
  record.config_json = config.ToJson();
  record.status = "running";
  record.created_ms = UnixMsNow();
  record.id = store.CreateExperiment(record, PlanCells(config));
  return record;
}

enum class CellEnd { kDone, kStopped, kLost };

/// One claimed cell: its model (stored already, or trained now and stored
/// under the claim), then its trials not finished yet, then done.
CellEnd RunCell(db::Store& store, const ExperimentConfig& config, std::int64_t experiment_id,
                db::CellClaim& claim, ProgressView& view, ExperimentOutcome& outcome,
                const std::atomic<bool>* stop) {
  const db::ExperimentCell& cell = claim.cell();
  ExperimentProgress& p = view.p();
  view.StartCell(cell);
  const double train_units = TrainUnits(config, cell.demo_count);
  std::optional<ModelRecord> model;
  if (cell.model_id) {
    model = store.GetModel(*cell.model_id);
    view.Passed(train_units, 0.0);
  } else {
    TrainRequest req;
    req.rep = cell.rep;
    req.demos = cell.demo_count;
    req.seed = cell.seed;
    req.split_seed = config.pool_seed;
    req.epochs = config.epochs;
    req.min_steps = config.min_steps;
    req.driver = "sim";
    req.demo_ids = config.demo_ids;
    req.experiment_id = experiment_id;
    req.cell = &claim;
    std::atomic<bool> cancel{false};
    bool lost = false;
    const double start = view.Elapsed();
    try {
      TrainedModel m = TrainAndStore(
          store, req,
          [&](const nn::TrainProgress& tp) {
            view.Training(tp, view.Elapsed() - start, train_units);
            if (Stopped(stop)) cancel = true;
            if (!claim.Renew()) lost = cancel = true;
          },
          &cancel);
      model = std::move(m.record);
    } catch (const nn::TrainingCancelled&) {
      return lost ? CellEnd::kLost : CellEnd::kStopped;
    } catch (const db::StoreError&) {
      if (!claim.Renew(true)) return CellEnd::kLost;  // taken over: its holder stores the model
      throw;
    }
    ++outcome.models_trained;
    view.Passed(train_units, view.Elapsed() - start);
  }

  const std::vector<TrialInfo> existing = store.ListTrials(experiment_id);
  const auto plan = TrialPlan(config, cell.seed);
  const sim::Bench bench = ParseBench(config.bench);  // every trial on the experiment's bench
  reports::SuccessCount success;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    if (Stopped(stop)) return CellEnd::kStopped;
    if (!claim.Renew()) return CellEnd::kLost;
    p.trial = static_cast<int>(k) + 1;
    const auto done = std::find_if(existing.begin(), existing.end(), [&](const TrialInfo& t) {
      return t.model_id == model->id && t.seed == plan[k].seed && t.offset == plan[k].offset &&
             Finished(t);
    });
    TrialOutcome result;
    if (done != existing.end()) {
      result = done->outcome;
      view.Passed(1.0, 0.0);
    } else {
      const double start = view.Elapsed();
      SimTrialRequest req;
      req.model_id = model->id;
      req.offset = plan[k].offset;
      req.seed = plan[k].seed;
      req.experiment_id = experiment_id;
      req.bench = bench;
      result = RunSimTrialAndStore(store, *model, req, stop).info.outcome;
      ++outcome.trials_run;
      view.Passed(1.0, view.Elapsed() - start);
    }
    if (std::abs(plan[k].offset) >= 1.0) success.Add(result);
    p.eta_seconds = view.Eta(0.0);
    view.Report("trials");
  }
  if (Stopped(stop)) return CellEnd::kStopped;  // the last trial may have been aborted
  if (!claim.Finish()) return CellEnd::kLost;
  p.message = "count " + std::to_string(cell.demo_count) + " " + std::string(ToString(cell.rep)) +
              " seed " + std::to_string(cell.seed) + ": model " + std::to_string(model->id) +
              "  MSE x1e-3 train " + MilliMse(model->train_mse.overall) + " test " +
              MilliMse(model->test_mse.overall) + "  success " + std::to_string(success.successes) +
              "/" + std::to_string(success.trials);
  view.Report("trials");
  return CellEnd::kDone;
}

}  // namespace

ExperimentOutcome RunExperiment(db::Store& store, const ExperimentConfig& config_in,
                                std::optional<std::int64_t> resume_id,
                                const ExperimentProgressFn& progress,
                                const std::atomic<bool>* stop) {
  ExperimentConfig config = config_in;
  ProgressView view(progress, config);
  ExperimentRecord record = OpenOrCreate(store, config, resume_id, view, stop);
  ExperimentOutcome outcome;
  outcome.id = record.id;
  view.p().experiment_id = record.id;

  // Take the next cell nobody holds until none is left; another run of the
  // same experiment does the same, so the two share the cells.
  while (!Stopped(stop)) {
    view.SetCells(store.ListExperimentCells(record.id));
    const std::unique_ptr<db::CellClaim> claim = store.ClaimCell(record.id);
    if (!claim) break;
    if (RunCell(store, config, record.id, *claim, view, outcome, stop) == CellEnd::kStopped) break;
  }

  const std::vector<db::ExperimentCell> cells = store.ListExperimentCells(record.id);
  outcome.complete = std::all_of(cells.begin(), cells.end(), [](const db::ExperimentCell& c) {
    return c.status == db::CellStatus::kDone;
  });
  outcome.stopped = Stopped(stop);
  outcome.cells_held_elsewhere =
      static_cast<int>(std::count_if(cells.begin(), cells.end(), [](const db::ExperimentCell& c) {
        return c.status == db::CellStatus::kClaimed;
      }));
  if (outcome.complete) {
    record = store.GetExperiment(record.id);
    if (record.status != "complete") {
      record.status = "complete";
      record.finished_ms = UnixMsNow();
      store.UpdateExperiment(record);
    }
  }
  outcome.seconds = view.Elapsed();
  view.p().eta_seconds = 0.0;
  view.Report("done");
  return outcome;
}

}  // namespace bc::app
