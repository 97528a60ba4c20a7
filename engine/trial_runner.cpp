#include "engine/trial_runner.hpp"

#include <algorithm>
#include <chrono>

#include "engine/behaviour.hpp"
#include "engine/recorder.hpp"
#include "engine/safety.hpp"

namespace bc {

TrialResult RunTrial(Arm& arm, Camera& camera, ControlPolicy& policy, Judge& judge, Clock& clock,
                     TrialInfo info, TrialSink& sink, const TrialOptions& options,
                     const std::atomic<bool>* abort) {
  TrialResult result;
  result.steps.reserve(options.steps);
  const JointLimits& limits = arm.Limits();
  Frame frame;
  Status fault;
  bool aborted = false;
  ClosureDetector detector;
  int closures = 0;

  const LoopPriority priority(options.realtime && !clock.IsVirtual());
  result.loop_scheduling = priority.note();

  clock.Restart();
  for (int t = 0; t < options.steps; ++t) {
    clock.WaitNextTick();  // the clock counts late ticks and the worst period
    if (abort != nullptr && abort->load()) {
      aborted = true;
      break;
    }
    TrialStep step;
    step.index = t;
    step.t_ms = clock.NowMs();
    if (fault = SenseTick(camera, arm, frame, step.joints); !fault) break;
    if (t == 0) {
      detector = ClosureDetector(step.joints[kGripper]);
      if (fault = policy.Reset(frame); !fault) break;
    }
    Joints target{};
    if (fault = policy.Act(frame, step.joints, target); !fault) break;
    if (!AllFinite(target)) {
      fault = Status::Fault(StatusCode::kNonFinite, "policy produced a non-finite joint target");
      break;
    }
    step.command = SafetyClamp(target, step.joints, limits);
    step.truth = judge.Observe();
    if (fault = arm.Write(step.command); !fault) break;
    if (options.store_frames) step.frame = frame;
    const auto handed = std::chrono::steady_clock::now();
    fault = sink.AppendStep(step);
    result.longest_append_ms = std::max(
        result.longest_append_ms,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - handed)
            .count());
    if (!fault) break;
    if (detector.Update(step.joints[kGripper])) ++closures;
    result.steps.push_back(std::move(step));
    if (options.on_step) options.on_step(result.steps.back(), frame, closures);
  }
  // The outcome is judged on what ended the trial; a failing e-stop (after a
  // fault or a stop) is reported in `fault` and `status`.
  // A command refused by a latched stop is the stop, not a fault to report.
  const bool latched = fault.code() == StatusCode::kEstop;
  if (latched) fault = Status::Ok();
  const bool estopped = latched || (aborted && options.estop != nullptr && options.estop->load());
  const TrialEnd end = estopped      ? TrialEnd::kEstopped
                       : aborted     ? TrialEnd::kAborted
                       : !fault.ok() ? TrialEnd::kFault
                                     : TrialEnd::kRan;
  if (end != TrialEnd::kRan) fault = WithFailedStop(fault, arm.EmergencyStop());

  const TrialScore score = judge.Score(result.steps, end);
  info.step_count = static_cast<int>(result.steps.size());
  info.behaviour = MeasureBehaviour(result.steps);
  info.closures = score.closures;
  info.outcome = score.outcome;
  info.reason = score.reason;
  info.judgement = score.judgement;
  info.rule = judge.Rule();
  info.scorer = judge.Scorer();
  info.fault = fault.what();
  info.ended_ms = UnixMsNow();
  result.late_ticks = clock.LateTicks();
  info.clock = clock.IsVirtual() ? "virtual" : "wall";
  info.late_ticks = result.late_ticks;
  info.worst_period_ms = clock.IsVirtual() ? std::nullopt : clock.WorstPeriodMs();
  const Status finished = sink.Finish(info);
  result.info = std::move(info);
  result.status = fault ? finished : fault;
  return result;
}

}  // namespace bc
