#pragma once
// The closed-loop trial (paper, Sec. III): 10 s at 10 Hz. Each step: grab
// frame -> policy (history of H frames) -> a[t+1] -> SafetyClamp to joint
// limits and max change per tick -> command. Every step is stored; closures
// are detected live; the Judge scores the whole log at the end.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "engine/arm.hpp"
#include "engine/camera.hpp"
#include "engine/clock.hpp"
#include "engine/control_policy.hpp"
#include "engine/judge.hpp"
#include "engine/sinks.hpp"

namespace bc {

struct TrialOptions {
  int steps = 100;            ///< 10.0 s at 10 Hz
  bool store_frames = false;  ///< keep each step's frame with the trial
  /// Set (with `abort`) when the stop is the emergency stop: the trial then
  /// ends e-stopped rather than aborted. May be null.
  const std::atomic<bool>* estop = nullptr;
  /// After each stored step (live view, closure counter). May be empty.
  std::function<void(const TrialStep&, const Frame&, int closures)> on_step;
  /// On a wall clock, run the loop under LoopPriority (engine/recorder.hpp).
  bool realtime = true;
};

struct TrialResult {
  /// As finished: outcome, reason, closures, scorer, fault, and the loop's
  /// clock, late ticks and worst period (Clock::LateTicks, WorstPeriodMs).
  TrialInfo info;
  std::vector<TrialStep> steps;
  Status status;       ///< the fault, if one ended the trial
  int late_ticks = 0;  ///< Clock::LateTicks at the end (a wall clock only)
  /// The longest a step waited in sink.AppendStep, ms (RecordResult's).
  double longest_append_ms = 0.0;
  /// How the loop's thread was scheduled (LoopPriority::note()); empty on a
  /// virtual clock.
  std::string loop_scheduling;
};

/// Runs one trial. A fault (driver error, non-finite policy output, store
/// error) stops the arm (EmergencyStop holds the pose), keeps the steps stored
/// so far and scores the trial as a failure with reason `fault`. `abort`
/// (may be null) is polled every step: the operator's abort ends the trial as
/// `aborted`, or `estopped` when options.estop is set too. An arm that refuses
/// a command because its emergency stop latched (StatusCode::kEstop) ends the
/// trial `estopped` as well: the stop, not the policy, ended it. Aborted and
/// e-stopped trials are not counted in k/n. A failing EmergencyStop (after a
/// fault or a stop) is reported in `status` and `info.fault` without changing
/// the outcome. Never throws for faults.
TrialResult RunTrial(Arm& arm, Camera& camera, ControlPolicy& policy, Judge& judge, Clock& clock,
                     TrialInfo info, TrialSink& sink, const TrialOptions& options = {},
                     const std::atomic<bool>* abort = nullptr);

}  // namespace bc
