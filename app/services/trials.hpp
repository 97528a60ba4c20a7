#pragma once
// Running closed-loop trials of a stored model and storing every step and
// the score: in the simulator on a virtual clock, or on any arm and camera
// with an operator's judge.
// Errors a user can fix throw CliError with one line; nothing is stored by a
// call that throws before its first write.
#include <atomic>
#include <cstdint>
#include <optional>

#include "db/store.hpp"
#include "drivers/sim/bench.hpp"
#include "engine/nn/policy.hpp"
#include "engine/records.hpp"
#include "engine/trial_runner.hpp"

namespace bc::app {

/// A stored model behind the trial loop's interface (its steps count as
/// Cost::kTrialPolicy when a cost meter is active).
class LearnedPolicy final : public ControlPolicy {
 public:
  explicit LearnedPolicy(const ModelRecord& model) : policy_(model) {}
  Status Reset(const Frame& first) override {
    policy_.Reset(first);
    return {};
  }
  Status Act(const Frame& newest, const Joints& current, Joints& target) override;

 private:
  nn::Policy policy_;
};

struct SimTrialRequest {
  std::int64_t model_id = 0;
  double offset = -1.0;    ///< plant placement, -1 left .. +1 right
  std::uint64_t seed = 0;  ///< scene (plant, lighting, noise) of this trial
  std::optional<std::int64_t> experiment_id;
  bool store_frames = false;
  TrialOptions options;  ///< steps, live-view callback
  /// The bench of the trial; empty: the bench of the model's training demos.
  std::optional<sim::Bench> bench;
  int camera_latency_ms = 0;  ///< the sim camera shows the arm this long before the grab
};

/// Runs one closed-loop trial of `model` in the simulator (virtual clock),
/// stores every step and the automatic score, and returns the result.
TrialResult RunSimTrialAndStore(db::Store& store, const ModelRecord& model,
                                const SimTrialRequest& request,
                                const std::atomic<bool>* abort = nullptr);

/// Runs one closed-loop trial of `model` on any arm and camera (the real arm,
/// with an OperatorJudge), storing every step and the score. `info` gives
/// model_id, placement, driver and seed; started_ms, notes and clock (when
/// empty, from `clock`) are filled here. On a wall clock a writer thread
/// commits the steps (QueuedTrialSink): the loop never waits on the store.
TrialResult RunTrialAndStore(db::Store& store, const ModelRecord& model, Arm& arm, Camera& camera,
                             Clock& clock, Judge& judge, TrialInfo info,
                             const TrialOptions& options = {},
                             const std::atomic<bool>* abort = nullptr);

}  // namespace bc::app
