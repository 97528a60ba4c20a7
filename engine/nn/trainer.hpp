#pragma once
// Behaviour-cloning training of the cnn4-lstm policy (DESIGN.md, issue 4):
// standardised targets, MSE loss, Adam, the checkpoint with the best val MSE.
//
// Batches. kFrameSharing (default): each demo's windows are cut into
// contiguous runs of ceil(batch / runs_per_batch) windows (a random phase per
// demo and epoch), the runs are shuffled and runs_per_batch of them make one
// Adam step; a run's frames are encoded once. kIid: windows shuffled
// individually, `batch` per step (the speed trick's control).
//
// Length: a stopping rule that scales with the data, not a fixed epoch
// count (TrainLength). The validation MSE is measured after every epoch and
// the checkpoint kept is the epoch with the lowest. The budget is counted in
// epochs, so in Adam steps it grows with the data (an epoch of 2 demos is a
// few steps, of 64 demos over a hundred): at most
// most = max(hyper.epochs, ceil(min_steps / steps per epoch)) epochs, at
// least min(most, max(patience, ceil(min_steps / steps per epoch))). Between
// the two, training stops once `patience` epochs have passed without the best
// validation MSE improving by kMinImprovement. A model whose best epoch is
// its last stopped while still improving (StillImproving). With patience 0
// (models stored before) it runs exactly `most` epochs. What ran and why it
// stopped is written into ModelRecord::notes.
//
// Determinism: the same data, options and seed give bit-identical weights for
// any thread count (batch_trainer.hpp).
#include <atomic>
#include <functional>
#include <stdexcept>
#include <vector>

#include "engine/nn/windows.hpp"
#include "engine/records.hpp"

namespace bc::nn {

enum class BatchMode { kFrameSharing, kIid };

/// A new best validation MSE resets the patience only when it is this much
/// lower (relative): noise-level gains do not keep training alive.
inline constexpr double kMinImprovement = 0.005;

/// The epochs a training run takes at least and at most.
struct EpochBudget {
  int least = 0, most = 0;
};
EpochBudget TrainLength(const HyperParams& hyper, int min_steps, int steps_per_epoch);

struct TrainOptions {
  ActionRep rep = ActionRep::kDelta;
  HyperParams hyper;    ///< history, sizes, lr, batch, epochs, seed
  int min_steps = 300;  ///< Adam steps at least, whatever the epoch count
  BatchMode mode = BatchMode::kFrameSharing;
  int runs_per_batch = 2;  ///< kFrameSharing: contiguous runs per step
  int threads = 2;
  /// The trainer's worker threads run behind every normal thread (SCHED_BATCH,
  /// nice 19: thread_priority.hpp), for training beside a 10 Hz loop. The
  /// calling thread, which trains too, is the caller's to lower.
  bool background = false;
};

/// Where one Train call's time went, and over how many windows (a window is
/// one prediction: forward and backward in an Adam step, forward only when
/// evaluated).
struct TrainStats {
  double step_seconds = 0, eval_seconds = 0;
  long step_windows = 0, eval_windows = 0;
  int epochs = 0;
};

/// Demos already split by the caller (split.hpp); pointers stay valid during Train.
struct TrainSet {
  std::vector<const DemoData*> train, val, test;
  std::uint64_t split_seed = 0;
};

struct TrainProgress {
  int epoch = 0, epochs = 0;   ///< 1-based epoch of the batch just done; the most
  int batch = 0, batches = 0;  ///< 1-based batch within the epoch
  double loss = 0.0;           ///< this batch's standardised MSE
  double val_mse = 0.0;        ///< last finished epoch's val MSE, rad^2 (NaN before)
  double eta_seconds = 0.0;    ///< assuming every epoch up to `epochs` runs
  int least_epochs = 0;        ///< the least epochs (TrainLength); = epochs without patience
  int patience = 0;            ///< the options' patience (0: every epoch runs)
};
using ProgressFn = std::function<void(const TrainProgress&)>;

class TrainingCancelled : public std::runtime_error {
 public:
  TrainingCancelled() : std::runtime_error("training cancelled") {}
};

/// Trains and fills everything of a ModelRecord but id, created_ms,
/// experiment_id and code_version. `progress` is called on this thread after
/// every batch. Throws std::invalid_argument (one line) when a split is empty
/// or a demo has fewer than 2 frames or mismatched joints; TrainingCancelled
/// when *cancel becomes true (checked every batch).
/// `stats`, when given, receives the time split.
ModelRecord Train(const TrainSet& data, const TrainOptions& options,
                  const ProgressFn& progress = {}, const std::atomic<bool>* cancel = nullptr,
                  TrainStats* stats = nullptr);

}  // namespace bc::nn
