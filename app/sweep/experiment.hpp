#pragma once
// The paper's experiment as one resumable sweep (issue 5): a pool of sim
// demos split 80/10/10, one model per (seed, demo count, representation),
// trials at the demonstrated placements and at offsets never demonstrated.
// Everything lands in the store under one experiment id; a cell whose model
// and trials are stored is never redone, and a cell claimed by one run is
// not worked on by another.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "drivers/rehearsal/rig.hpp"
#include "drivers/sim/bench.hpp"
#include "drivers/sim/sim_operator.hpp"
#include "engine/nn/trainer.hpp"
#include "engine/records.hpp"

namespace bc::app {

struct ExperimentConfig {
  std::vector<int> counts{2, 4, 8, 16, 32, 64};
  std::vector<ActionRep> reps{ActionRep::kDelta, ActionRep::kPosition};
  /// Model seeds; one model per seed and cell. Three: success varies between
  /// training runs more than between trials, and one run per cell cannot show it.
  std::vector<std::uint64_t> seeds{0, 1, 2};
  int trials = 20;  ///< per model at the demonstrated placements, alternating left/right
  std::vector<double> offsets{-0.5, -0.25, 0.25, 0.5};  ///< never demonstrated
  int gen_trials = 2;                                   ///< per model and intermediate offset
  int pool = 80;                ///< demos in the pool: 80/10/10 leaves 64 to train on
  std::uint64_t pool_seed = 0;  ///< seeds the split, the nested draws and new demos
  int epochs = 100;             ///< the most per model (nn::TrainLength)
  int patience = 10;            ///< 0 in sweeps stored before the stopping rule: every epoch ran
  int min_steps = 300;
  std::vector<std::int64_t> demo_ids;  ///< the pool, fixed when the experiment starts
  /// Where the pool is recorded and every trial runs (stored as its id,
  /// "randomised" or "bench:SEED"): one bench per experiment, so its cells
  /// compare alike.
  sim::Bench bench = sim::Bench::FromSeed(sim::kDefaultBenchSeed);
  /// Who records the pool's new demos (and whose stored demos it reuses):
  /// the human-like operator, or the earlier scripted expert (the ablation).
  sim::SimOperator sim_operator = sim::SimOperator::kHumanLike;
  /// "sim" (the simulator on a virtual clock) or "rehearsal" (the real
  /// SSC-32U driver over a pty to the simulated board, on the wall clock):
  /// where the pool is recorded and every trial runs; a pool never mixes them.
  std::string driver = "sim";
  /// Runtime only, never stored: the rig a rehearsal sweep runs on (one arm:
  /// one cell at a time). Required when driver is "rehearsal".
  rehearsal::RehearsalRig* rig = nullptr;

  /// The `--quick` sweep: demo counts 2 and 4, short training, few trials.
  static ExperimentConfig Quick();
  std::string ToJson() const;
  /// Throws CliError on malformed or inconsistent stored config.
  static ExperimentConfig FromJson(const std::string& text);
  /// Throws CliError naming the first inconsistent setting.
  void Validate() const;
};

struct ExperimentProgress {
  std::int64_t experiment_id = 0;
  int cell = 0, cells = 0;  ///< 1-based cell being worked on
  int demo_count = 0;
  ActionRep rep = ActionRep::kDelta;
  std::uint64_t seed = 0;
  std::string phase;          ///< "pool", "train", "trials", "done"
  std::string bench;          ///< the experiment's bench id
  nn::TrainProgress train;    ///< while training
  int trial = 0, trials = 0;  ///< trial k of n of this cell
  double elapsed_seconds = 0.0;
  double eta_seconds = 0.0;  ///< NaN while unknown
  std::string message;       ///< a finished cell's summary line, else empty
};
using ExperimentProgressFn = std::function<void(const ExperimentProgress&)>;

struct ExperimentOutcome {
  std::int64_t id = 0;
  bool complete = false;  ///< every cell done (by this call or any other run)
  bool stopped = false;   ///< ended by `stop`; resume with the same id
  /// Cells other runs still held when this call found nothing left to take.
  int cells_held_elsewhere = 0;
  int models_trained = 0, trials_run = 0;  ///< by this call (resume skips finished work)
  double seconds = 0.0;
};

/// Runs (resume_id empty) or resumes an experiment. A new experiment's cells
/// are stored with it; the call then claims one cell at a time (the next
/// pending one, or one whose holder is gone; db/cell_claim.hpp), so several
/// runs of one experiment, in threads or processes, share its cells and no
/// cell gets two models. It ends when no cell is left to take. `stop` (may
/// be null) ends it early between steps, keeping what is finished and
/// releasing the cell; a half-trained model is not stored. Throws CliError
/// for bad settings before storing anything.
///
/// `jobs` cells are worked on at once, each on its own thread and store
/// connection with TrainThreadsPerJob(jobs) training threads; the trained
/// weights do not depend on either, so neither changes a result. The
/// callback is called on one thread at a time: every progress line of the
/// calling thread, and the finished-cell lines (message) of the others.
ExperimentOutcome RunExperiment(db::Store& store, const ExperimentConfig& config,
                                std::optional<std::int64_t> resume_id,
                                const ExperimentProgressFn& progress,
                                const std::atomic<bool>* stop = nullptr, int jobs = 1);

/// Refuses (CliError) a rehearsal sweep without its rig, or a rig for a sim sweep.
void RequireRig(const ExperimentConfig& config, std::int64_t id);

/// Training threads of each of `jobs` concurrent cells: the CPUs this
/// process may use shared out, 1 or 2 (the trainer splits a batch in two).
int TrainThreadsPerJob(int jobs);

/// Refuses (CliError) resuming experiment `id`, stored with `stored`, on a
/// bench other than its own: `bench` is the one --bench asked for.
void RequireSameBench(const ExperimentConfig& stored, std::int64_t id, const sim::Bench& bench);

}  // namespace bc::app
