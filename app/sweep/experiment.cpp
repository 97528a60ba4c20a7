#include "app/sweep/experiment.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <tuple>

#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/common/limits.hpp"
#include "app/common/progress.hpp"
#include "app/services/rehearsal.hpp"
#include "app/sweep/cell.hpp"
#include "app/sweep/plan.hpp"
#include "app/sweep/progress.hpp"
#include "db/cell_claim.hpp"
#include "engine/recorder.hpp"

namespace bc::app {

ExperimentConfig ExperimentConfig::Quick() {
  ExperimentConfig c;
  c.counts = {2, 4};
  c.seeds = {0};
  c.trials = 2;
  c.offsets = {0.5};
  c.gen_trials = 1;
  c.pool = 12;
  c.epochs = 5;
  c.patience = 3;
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
  j["patience"] = patience;
  j["min_steps"] = min_steps;
  j["demo_ids"] = demo_ids;
  j["bench"] = bench.Id();
  j["operator"] = sim::SimOperatorName(sim_operator);
  j["driver"] = driver;
  return j.dump();
}

ExperimentConfig ExperimentConfig::FromJson(const std::string& text) {
  ExperimentConfig c;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.is_object() && j.value("kind", "") == "console") {
      throw CliError("it is the console's work, not a sweep: nothing plans, resumes or works it");
    }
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
    c.patience = j.value("patience", 0);  // sweeps before the stopping rule ran every epoch
    c.min_steps = j.at("min_steps").get<int>();
    c.demo_ids = j.at("demo_ids").get<std::vector<std::int64_t>>();
    // Experiments stored before benches were chosen all ran on the randomised scenes.
    c.bench = ParseBench(j.value("bench", sim::Bench::Randomised().Id()));
    // Sweeps stored before the operator was chosen recorded with the default one.
    const std::string op = j.value("operator", sim::SimOperatorName(sim::SimOperator::kHumanLike));
    const auto parsed = sim::ParseSimOperator(op);
    if (!parsed) throw CliError("stored experiment config: unknown operator '" + op + "'");
    c.sim_operator = *parsed;
    c.driver = j.value("driver", "sim");
  } catch (const nlohmann::json::exception& e) {
    throw CliError(std::string("stored experiment config is malformed: ") + e.what());
  }
  c.Validate();
  return c;
}

void ExperimentConfig::Validate() const {
  // The same ranges as the command line's checks (app/common/limits.hpp), for settings
  // built in code or read back from a stored sweep.
  if (driver != "sim" && driver != kRehearsalDriver) {
    throw CliError("experiment driver '" + driver + "': sim or rehearsal");
  }
  if (counts.empty()) throw CliError("--counts: at least one demo count");
  for (int n : counts) RequireIntIn("--counts", n, 1, kMaxCount, kMaxCountWhy);
  if (reps.empty()) throw CliError("--reps: at least one of delta, position");
  if (seeds.empty()) throw CliError("--seeds: at least one seed");
  RequireIntIn("--trials", trials, 0, kMaxTrials);
  RequireIntIn("--gen-trials", gen_trials, 0, kMaxTrials);
  RequireIntIn("--pool", pool, kMinPool, kMaxDemos, kMaxDemosWhy);
  RequireIntIn("--epochs", epochs, 1, kMaxEpochs);
  RequireIntIn("--patience", patience, 0, kMaxEpochs);
  RequireIntIn("--min-steps", min_steps, 0, kMaxMinSteps);
  for (double o : offsets) {
    if (!(o > -1.0 && o < 1.0)) {
      throw CliError("--offsets: intermediate offsets lie strictly between -1 and 1");
    }
  }
  // A sweep's whole size, before anything is stored: every cell is one
  // model, every model runs its trials at left/right and at each offset.
  const std::int64_t cells = static_cast<std::int64_t>(counts.size()) *
                             static_cast<std::int64_t>(reps.size()) *
                             static_cast<std::int64_t>(seeds.size());
  if (cells > kMaxCells) {
    throw CliError("--counts x --reps x --seeds: " + std::to_string(cells) +
                   " cells; a sweep holds at most " + std::to_string(kMaxCells) +
                   " (one Slurm job array); split it into experiments");
  }
  const std::int64_t per_model =
      2 * std::int64_t{trials} + static_cast<std::int64_t>(offsets.size()) * gen_trials;
  if (cells * per_model > kMaxSweepTrials) {
    throw CliError("--trials, --offsets and --gen-trials: " + std::to_string(cells * per_model) +
                   " trials in " + std::to_string(cells) + " cells; a sweep runs at most " +
                   std::to_string(kMaxSweepTrials) + " (" + kMaxSweepTrialsWhy + ")");
  }
  const int max_count = *std::max_element(counts.begin(), counts.end());
  // SplitDemos keeps max(1, round(N/10)) demos each for val and test.
  const int held_out = 2 * std::max(1, static_cast<int>(std::lround(pool / 10.0)));
  if (pool - held_out < max_count) {
    throw CliError("--pool " + std::to_string(pool) + " leaves " + std::to_string(pool - held_out) +
                   " training demos, fewer than --counts " + std::to_string(max_count) + " needs");
  }
}

void RequireSameBench(const ExperimentConfig& stored, std::int64_t id, const sim::Bench& bench) {
  const std::string asked = bench.Id();
  const std::string own = stored.bench.Id();
  if (asked != own) {
    throw CliError("--bench " + asked + ": experiment " + std::to_string(id) + " runs on " + own +
                   "; resume it on its own bench (leave out --bench)");
  }
}

namespace {

/// Takes the next cell nobody holds until none is left; another run of the
/// same experiment (a thread of this one, or another process) does the
/// same, so they share the cells.
void WorkCells(db::Store& store, const ExperimentConfig& config, std::int64_t id,
               ProgressView& view, ExperimentOutcome& outcome, const std::atomic<bool>* stop,
               int train_threads) {
  while (!Stopped(stop)) {
    view.SetCells(store.ListExperimentCells(id));
    const std::unique_ptr<db::CellClaim> claim = store.ClaimCell(id);
    if (!claim) break;
    if (RunCell(store, store, config, id, *claim, view, outcome, stop, {}, train_threads) ==
        CellEnd::kStopped) {
      break;
    }
  }
}

/// A run that ends by a fault (a store that stopped taking writes, a full
/// disk) leaves its experiment `stopped` with the fault in its notes, not
/// `running` with nobody running it. Through a fresh connection, since the
/// faulty one may hold a failed transaction; when the store takes no write
/// at all the record stays as it was and the fault is still reported.
void RecordFault(const std::string& path, std::int64_t id, const std::exception_ptr& error) {
  std::string what = "unknown error";
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  try {
    db::Store own(path);
    ExperimentRecord e = own.GetExperiment(id);
    if (e.status == "complete") return;
    e.status = "stopped";
    e.notes += std::string(e.notes.empty() ? "" : "\n") + "stopped by a fault: " + what;
    own.UpdateExperiment(e);
  } catch (...) {
  }
}

}  // namespace

int TrainThreadsPerJob(int jobs) {
  // The CPUs this process may run on (a Slurm task's own, under its
  // affinity), not the machine's.
  cpu_set_t set;
  CPU_ZERO(&set);
  const int cores = sched_getaffinity(0, sizeof set, &set) == 0
                        ? std::max(1, CPU_COUNT(&set))
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::clamp(cores / std::max(1, jobs), 1, 2);  // the trainer splits a batch in two
}

void RequireRig(const ExperimentConfig& c, std::int64_t id) {
  if (c.driver == kRehearsalDriver && c.rig == nullptr) {
    throw CliError((id > 0 ? "experiment " + std::to_string(id) : std::string("a sweep")) +
                   " on the rehearsal rig runs with --arm rehearsal (one process, no shards)");
  }
  if (c.driver != kRehearsalDriver && c.rig != nullptr) {
    throw CliError((id > 0 ? "experiment " + std::to_string(id) : std::string("a sweep")) +
                   " in the simulator runs with --sim, not on the rehearsal rig");
  }
}

ExperimentOutcome RunExperiment(db::Store& store, const ExperimentConfig& config_in,
                                std::optional<std::int64_t> resume_id,
                                const ExperimentProgressFn& progress, const std::atomic<bool>* stop,
                                int jobs) {
  jobs = config_in.rig != nullptr ? 1 : std::max(1, jobs);  // one arm: one cell at a time
  ExperimentConfig config = config_in;
  // The caller's callback runs on one thread at a time: every line of this
  // thread, and the finished-cell lines of the others.
  std::mutex report;
  const ExperimentProgressFn mine = [&](const ExperimentProgress& p) {
    const std::lock_guard<std::mutex> lock(report);
    if (progress) progress(p);
  };
  ProgressView view(mine, config, jobs);
  if (!resume_id) RequireRig(config, 0);  // before a pool is recorded anywhere
  const ExperimentRecord created = resume_id
                                       ? OpenExperiment(store, *resume_id, config)
                                       : PlanExperiment(
                                             store, config, [&] { view.Report("pool"); }, stop);
  config.rig = config_in.rig;  // a resume read the stored settings, which hold no rig
  RequireRig(config, created.id);
  ExperimentRecord record = created;
  ExperimentOutcome outcome;
  outcome.id = record.id;
  view.p().experiment_id = record.id;

  const int train_threads = TrainThreadsPerJob(jobs);
  const ExperimentProgressFn theirs = [&](const ExperimentProgress& p) {
    if (!p.message.empty()) mine(p);
  };
  std::vector<ExperimentOutcome> side(static_cast<std::size_t>(jobs - 1));
  std::vector<std::exception_ptr> errors(side.size());
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < side.size(); ++k) {
    threads.emplace_back([&, k] {
      try {
        db::Store own(store.path());  // one connection per thread
        ProgressView own_view(theirs, config, jobs);
        own_view.p().experiment_id = record.id;
        WorkCells(own, config, record.id, own_view, side[k], stop, train_threads);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    });
  }
  std::exception_ptr error;
  try {
    WorkCells(store, config, record.id, view, outcome, stop, train_threads);
  } catch (...) {
    error = std::current_exception();
  }
  for (std::thread& t : threads) t.join();
  for (std::exception_ptr& e : errors) {
    if (!error) error = e;
  }
  if (error) {
    RecordFault(store.path(), record.id, error);
    std::rethrow_exception(error);
  }
  for (const ExperimentOutcome& o : side) {
    outcome.models_trained += o.models_trained;
    outcome.trials_run += o.trials_run;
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
