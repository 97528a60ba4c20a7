#include "engine/recorder.hpp"

#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "engine/nn/thread_priority.hpp"
#include "engine/safety.hpp"

namespace bc {

std::int64_t UnixMsNow() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {
double MsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

double AchievedHz(int frames, std::int64_t first_ms, std::int64_t last_ms) {
  if (frames < 2 || last_ms <= first_ms) return 0.0;
  return (frames - 1) * 1000.0 / static_cast<double>(last_ms - first_ms);
}
}  // namespace

LoopPriority::LoopPriority(bool raise) {
  if (!raise) return;
  old_policy_ = ::sched_getscheduler(0);
  sched_param old{};
  ::sched_getparam(0, &old);
  old_priority_ = old.sched_priority;
  sched_param fifo{};
  fifo.sched_priority = kLoopFifoPriority;
  if (::sched_setscheduler(0, SCHED_FIFO, &fifo) == 0) {
    raised_ = true;
    note_ = nn::ThisThreadScheduling();
  } else {
    note_ = nn::ThisThreadScheduling() + " (SCHED_FIFO refused: " + std::strerror(errno) + ")";
  }
}

LoopPriority::~LoopPriority() {
  if (!raised_) return;
  sched_param old{};
  old.sched_priority = old_priority_;
  ::sched_setscheduler(0, old_policy_, &old);  // leaving FIFO is always permitted
}

Status WithFailedStop(const Status& first, const Status& stop) {
  if (stop) return first;
  if (first) return Status::Fault(StatusCode::kEstop, "emergency stop failed: " + stop.what());
  return Status::Fault(first.code(), first.what() + "; emergency stop failed: " + stop.what());
}

Status SenseTick(Camera& camera, Arm& arm, Frame& frame, Joints& joints) {
  if (Status s = camera.Grab(frame); !s) return s;
  if (Status s = arm.Read(joints); !s) return s;
  if (!AllFinite(joints)) {
    return Status::Fault(StatusCode::kNonFinite, "arm reported non-finite joint positions");
  }
  return Status::Ok();
}

RecordResult RecordDemo(Arm& arm, Camera& camera, Teleop& teleop, Clock& clock, DemoInfo info,
                        DemoSink& sink, const RecordOptions& options,
                        const std::atomic<bool>* stop) {
  RecordResult result;
  FrameRecord rec;
  std::int64_t first_ms = 0;
  std::int64_t last_ms = 0;
  Status fault;
  DemoStatus end = DemoStatus::kCutShort;
  const JointLimits& limits = arm.Limits();
  const LoopPriority priority(options.realtime && !clock.IsVirtual());
  result.loop_scheduling = priority.note();

  clock.Restart();
  int tick = 0;
  for (; tick < options.max_ticks; ++tick) {
    clock.WaitNextTick();  // the clock counts late ticks and the worst period
    if (stop != nullptr && stop->load()) {
      fault = Status::Fault(StatusCode::kInterrupted, "interrupted by the operator");
      break;
    }
    rec.index = tick;
    rec.t_ms = clock.NowMs();
    if (fault = SenseTick(camera, arm, rec.frame, rec.joints); !fault) break;
    if (fault = teleop.Poll(rec.command); !fault) break;
    if (rec.command.Has(kButtonEStop)) {
      fault = Status::Fault(StatusCode::kEstop, "emergency stop");
      break;
    }
    if (rec.command.Has(kButtonDiscard)) {
      end = DemoStatus::kDiscarded;
      break;
    }
    Joints target = rec.joints;
    for (int j = 0; j < kJointCount; ++j) target[j] += rec.command.velocity[j] * kTickSeconds;
    if (fault = arm.Write(SafetyClamp(target, rec.joints, limits)); !fault) break;
    const auto handed = std::chrono::steady_clock::now();
    fault = sink.Append(rec);
    result.longest_append_ms = std::max(result.longest_append_ms, MsSince(handed));
    if (!fault) break;
    if (tick == 0) {
      info.start_pose = rec.joints;
      first_ms = rec.t_ms;
    }
    last_ms = rec.t_ms;
    ++info.frame_count;
    if (options.on_tick) options.on_tick(rec);
    if (rec.command.Has(kButtonStop)) {
      end = DemoStatus::kComplete;
      break;
    }
  }
  if (tick == options.max_ticks)
    fault = Status::Fault(StatusCode::kTimeout, "demo reached the tick limit without a stop");

  if (end == DemoStatus::kCutShort || end == DemoStatus::kDiscarded) {
    // Hold the pose. A failing e-stop is always reported: alone (code kEstop)
    // or after the first fault, which keeps its code.
    const Status held = arm.EmergencyStop();
    if (!held) fault = WithFailedStop(fault, held);
  }
  info.status = end;
  info.fault = fault.what();
  info.late_ticks = clock.LateTicks();
  info.worst_period_ms = clock.IsVirtual() ? std::nullopt : clock.WorstPeriodMs();
  info.ended_ms = UnixMsNow();
  info.achieved_hz = AchievedHz(info.frame_count, first_ms, last_ms);
  const Status finished = sink.Finish(info);
  result.info = std::move(info);
  result.status = fault ? finished : fault;
  return result;
}

}  // namespace bc
