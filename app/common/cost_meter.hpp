#pragma once
// Where a sweep's time goes, for `bench`'s sweep cost model: the services
// (app/services/) add the seconds of each phase of demo recording,
// training and trials to the active meter, if any. Off (no meter) nothing
// is timed. Process-wide; the counters are atomic, so concurrent cells add
// up.
#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <vector>

namespace bc::app {

enum class Cost {
  kPool,         ///< recording sim demos, everything (inclusive)
  kPoolRender,   ///< of which the camera's frames
  kPoolStore,    ///< of which the store's appends and commits
  kTrainLoad,    ///< demo frames read from the store for training
  kTrain,        ///< the trainer: Adam steps, validation and test passes
  kModelStore,   ///< storing the trained model
  kTrial,        ///< closed-loop sim trials, everything (inclusive)
  kTrialRender,  ///< of which the camera's frames
  kTrialPolicy,  ///< of which the policy's steps
  kTrialStore,   ///< of which the store's appends and commits
  kCount
};

class CostMeter {
 public:
  void Add(Cost c, std::int64_t ns) { ns_[static_cast<int>(c)] += ns; }
  double Seconds(Cost c) const { return ns_[static_cast<int>(c)].load() / 1e9; }
  /// Training windows passed through Adam steps (epochs x windows).
  std::atomic<std::int64_t> windows{0};
  std::atomic<int> models{0}, trials{0}, demos{0};

  /// One model's training: the seconds and windows of its Adam steps
  /// (forward and backward) and of its evaluations (forward only: validation
  /// every epoch, then train, val and test once).
  struct TrainSample {
    double step_seconds = 0, step_windows = 0, eval_seconds = 0, eval_windows = 0;
  };
  void AddTrainSample(const TrainSample& s) {
    const std::lock_guard<std::mutex> lock(mu_);
    samples_.push_back(s);
  }
  std::vector<TrainSample> TrainSamples() const {
    const std::lock_guard<std::mutex> lock(mu_);
    return samples_;
  }

 private:
  std::array<std::atomic<std::int64_t>, static_cast<int>(Cost::kCount)> ns_{};
  mutable std::mutex mu_;
  std::vector<TrainSample> samples_;
};

/// The meter the services add to; null (the default) times nothing.
CostMeter* ActiveCostMeter();
void SetActiveCostMeter(CostMeter* meter);

/// Adds its lifetime to `c` of the active meter (reads no clock when none).
class CostScope {
 public:
  explicit CostScope(Cost c);
  ~CostScope();
  CostScope(const CostScope&) = delete;
  CostScope& operator=(const CostScope&) = delete;

 private:
  CostMeter* meter_;
  Cost cost_;
  std::int64_t start_ns_ = 0;
};

}  // namespace bc::app
