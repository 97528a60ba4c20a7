#pragma once
// Driving the arm to a pose one safe step a tick: read the pose back, step
// toward the goal through SafetyClamp, never from a guess. The console's Home
// and the command line's rehearsal episodes (app/services/rehearsal) share it.
#include <functional>

#include "engine/arm.hpp"
#include "engine/clock.hpp"

namespace bc {

struct HomeResult {
  Status status;      ///< a Read or Write fault (the arm was then stopped), else Ok
  Joints reached{};   ///< the last pose read back
  bool read = false;  ///< `reached` holds a read-back pose
  bool arrived = false;
  bool cancelled = false;
  double worst_rad = 0.0;  ///< the largest joint error at the end
  int worst_joint = 0;
};

/// Within this (radians) of the goal, read back, counts as there: a couple of
/// the SSC-32U's 10 us QP quanta.
inline constexpr double kArrivedRad = 0.02;

/// At most `max_ticks` ticks of `clock`: Read, then Write(SafetyClamp(goal)).
/// `cancelled` (may be empty) is asked each tick; `on_tick` (may be empty) gets
/// each command. A Read fault returns at once; a Write fault stops the arm
/// (EmergencyStop, reported with the fault when it fails too). A Write that
/// answers kEstop (a latched stop) returns cancelled.
HomeResult DriveTo(Arm& arm, Clock& clock, const Joints& goal, int max_ticks,
                   const std::function<bool()>& cancelled = {},
                   const std::function<void(const Joints&)>& on_tick = {});

}  // namespace bc
