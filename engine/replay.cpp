#include "engine/replay.hpp"

#include <cmath>
#include <cstdlib>

#include "engine/recorder.hpp"
#include "engine/safety.hpp"

namespace bc {

ReplayRun ReplayJoints(Arm& arm, Camera& camera, Clock& clock, const std::vector<Joints>& joints,
                       ReplaySink& sink, const std::atomic<bool>* stop,
                       const std::function<void(const ReplayTick&)>& on_tick, bool realtime) {
  ReplayRun run;
  const LoopPriority priority(realtime && !clock.IsVirtual());
  run.loop_scheduling = priority.note();
  const JointLimits& limits = arm.Limits();
  ReplayTick tick;
  Status fault;
  clock.Restart();
  const int n = static_cast<int>(joints.size());
  for (int t = 0; t < n; ++t) {
    clock.WaitNextTick();
    if (stop != nullptr && stop->load()) {
      fault = Status::Fault(StatusCode::kInterrupted, "interrupted by the operator");
      break;
    }
    tick.index = t;
    tick.t_ms = clock.NowMs();
    if (fault = SenseTick(camera, arm, tick.frame, tick.read); !fault) break;
    const bool last = t + 1 == n;
    tick.command =
        last ? tick.read : SafetyClamp(joints[static_cast<std::size_t>(t) + 1], tick.read, limits);
    if (!last) {
      if (fault = arm.Write(tick.command); !fault) break;
    }
    if (fault = sink.Append(tick); !fault) break;
    ++run.ticks;
    if (on_tick) on_tick(tick);
  }
  run.complete = fault.ok() && run.ticks == n;
  if (!run.complete) {
    const Status held = arm.EmergencyStop();
    if (!held) fault = WithFailedStop(fault, held);
  }
  run.status = fault;
  run.late_ticks = clock.LateTicks();
  run.worst_period_ms = clock.IsVirtual() ? std::nullopt : clock.WorstPeriodMs();
  return run;
}

double FrameDifference(const Frame& a, const Frame& b) {
  long sum = 0;
  for (int i = 0; i < kFrameBytes; ++i) sum += std::abs(int{a.rgb[i]} - int{b.rgb[i]});
  return static_cast<double>(sum) / kFrameBytes;
}

ReplayComparison CompareReplay(const std::vector<FrameRecord>& demo,
                               const std::vector<ReplayTick>& replay) {
  ReplayComparison c;
  c.frames = static_cast<int>(std::min(demo.size(), replay.size()));
  if (c.frames == 0) return c;
  Joints sq{};
  double all = 0.0, image = 0.0;
  for (int t = 0; t < c.frames; ++t) {
    const FrameRecord& d = demo[static_cast<std::size_t>(t)];
    const ReplayTick& r = replay[static_cast<std::size_t>(t)];
    for (int j = 0; j < kJointCount; ++j) {
      const double e = r.read[j] - d.joints[j];
      sq[j] += e * e;
      all += e * e;
      if (std::abs(e) > c.max_rad) {
        c.max_rad = std::abs(e);
        c.max_joint = j;
        c.max_frame = t;
      }
    }
    const double diff = FrameDifference(r.frame, d.frame);
    image += diff;
    if (t == 0) c.image_first = diff;
    if (t + 1 == c.frames) c.image_last = diff;
    if (diff > c.image_worst) {
      c.image_worst = diff;
      c.image_worst_frame = t;
    }
  }
  for (int j = 0; j < kJointCount; ++j) c.joint_rms[j] = std::sqrt(sq[j] / c.frames);
  c.rms_rad = std::sqrt(all / (c.frames * kJointCount));
  c.image_mean = image / c.frames;
  return c;
}

}  // namespace bc
