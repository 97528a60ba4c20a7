#pragma once
// The demonstration recording loop. One tick = grab frame, read joints a[t],
// poll the operator, command a[t+1] = SafetyClamp(a[t] + v*dt), store (frame,
// a[t], command, t). The same loop drives the real arm on a WallClock at 10 Hz
// and the simulator on a VirtualClock as fast as the CPU allows.
#include <atomic>
#include <functional>
#include <string>

#include "engine/arm.hpp"
#include "engine/camera.hpp"
#include "engine/clock.hpp"
#include "engine/records.hpp"
#include "engine/sinks.hpp"
#include "engine/teleop.hpp"

namespace bc {

struct RecordOptions {
  int max_ticks = 900;  ///< hard cap (90 s at 10 Hz): a demo that never stops is cut short
  /// Called after each stored tick (console live view, progress). May be empty.
  std::function<void(const FrameRecord&)> on_tick;
  /// On a wall clock, run the loop under LoopPriority (real-time scheduling
  /// where permitted). Off: as the calling thread is (a benchmark's baseline).
  bool realtime = true;
};

struct RecordResult {
  /// As finished: status, frame_count, achieved_hz, fault, and late_ticks and
  /// worst_period_ms from the clock (Clock::LateTicks, WorstPeriodMs; the
  /// worst period empty on a virtual clock).
  DemoInfo info;
  Status status;  ///< the fault that cut the demo short, if any
  /// The longest a tick waited in sink.Append, ms (steady clock): a direct
  /// store writer waits out another process's write lock here; a queued
  /// one (engine/queued_sink.hpp) only copies the frame.
  double longest_append_ms = 0.0;
  /// How the loop's thread was scheduled (LoopPriority::note()); empty on a
  /// virtual clock.
  std::string loop_scheduling;
};

/// Real-time scheduling for a loop on the wall clock, for the life of the
/// guard: SCHED_FIFO at priority kLoopFifoPriority on the calling thread,
/// so neither training (engine/nn/thread_priority.hpp) nor anything else at
/// normal priority delays a tick; the loop sleeps most of each period, so it
/// takes little CPU. Where FIFO is refused (no CAP_SYS_NICE, no RLIMIT_RTPRIO)
/// the thread keeps its scheduling and note() says so. The destructor
/// restores the policy the thread had. Not copyable.
class LoopPriority {
 public:
  static constexpr int kLoopFifoPriority = 10;
  /// `raise` false: changes nothing (a virtual clock, a baseline).
  explicit LoopPriority(bool raise);
  ~LoopPriority();
  LoopPriority(const LoopPriority&) = delete;
  LoopPriority& operator=(const LoopPriority&) = delete;
  bool realtime() const { return raised_; }
  /// "SCHED_FIFO priority 10", or the scheduling kept and why, e.g.
  /// "SCHED_OTHER nice 0 (SCHED_FIFO refused: Operation not permitted)".
  const std::string& note() const { return note_; }

 private:
  bool raised_ = false;
  int old_policy_ = 0;
  int old_priority_ = 0;
  std::string note_;
};

/// Records one demo into `sink`. Never throws for driver faults: a fault in
/// Grab/Read/Poll/Write/Append stops the arm (EmergencyStop holds the pose),
/// keeps every frame already stored and finishes the demo as cut_short with
/// the fault's text (a failing EmergencyStop is reported too, in
/// `status` and `info.fault`, even after a discard). `stop` (may be null) is polled each tick: when
/// set, the demo ends cut short "interrupted" (Ctrl-C, console e-stop). The operator's kButtonStop
/// ends it complete, kButtonDiscard discarded, kButtonEStop cut short after an emergency stop.
/// Allocates nothing per tick beyond what the sink and callback do.
RecordResult RecordDemo(Arm& arm, Camera& camera, Teleop& teleop, Clock& clock, DemoInfo info,
                        DemoSink& sink, const RecordOptions& options = {},
                        const std::atomic<bool>* stop = nullptr);

/// `first` (the fault that ended a loop, or ok) with a failed emergency stop
/// `stop` added: ok + failed stop is a kEstop fault; a fault keeps its code and
/// gains "; emergency stop failed: ...". `stop` ok returns `first`.
Status WithFailedStop(const Status& first, const Status& stop);

/// One tick's sensing, as every 10 Hz loop does it: grab the frame, read the
/// arm back; a non-finite read-back is a kNonFinite fault. The first fault is
/// returned, and what follows it is not done.
Status SenseTick(Camera& camera, Arm& arm, Frame& frame, Joints& joints);

/// Wall time helper for record timestamps (Unix epoch ms).
std::int64_t UnixMsNow();

}  // namespace bc
