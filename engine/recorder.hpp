#pragma once
// The demonstration recording loop. One tick = grab frame, read joints a[t],
// poll the operator, command a[t+1] = SafetyClamp(a[t] + v*dt), store (frame,
// a[t], command, t). The same loop drives the real arm on a WallClock at 10 Hz
// and the simulator on a VirtualClock as fast as the CPU allows.
#include <atomic>
#include <functional>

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
};

struct RecordResult {
  DemoInfo info;  ///< as finished: status, frame_count, achieved_hz, late_ticks, fault
  Status status;  ///< the fault that cut the demo short, if any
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

/// Wall time helper for record timestamps (Unix epoch ms).
std::int64_t UnixMsNow();

}  // namespace bc
