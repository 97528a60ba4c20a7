#include "engine/homing.hpp"

#include <cmath>

#include "engine/recorder.hpp"
#include "engine/safety.hpp"

namespace bc {

HomeResult DriveTo(Arm& arm, Clock& clock, const Joints& goal, int max_ticks,
                   const std::function<bool()>& cancelled,
                   const std::function<void(const Joints&)>& on_tick) {
  HomeResult r;
  auto measure = [&] {
    r.worst_rad = 0.0;
    for (int j = 0; j < kJointCount; ++j) {
      if (std::abs(r.reached[j] - goal[j]) > r.worst_rad) {
        r.worst_rad = std::abs(r.reached[j] - goal[j]);
        r.worst_joint = j;
      }
    }
  };
  clock.Restart();
  for (int tick = 0; tick <= max_ticks; ++tick) {
    clock.WaitNextTick();
    if (cancelled && cancelled()) {
      r.cancelled = true;
      return r;
    }
    if (r.status = arm.Read(r.reached); !r.status) return r;
    r.read = true;
    measure();
    r.arrived = r.reached == goal;
    if (r.arrived || tick == max_ticks) break;  // the last tick only reads back
    const Joints next = SafetyClamp(goal, r.reached, arm.Limits());
    if (const Status w = arm.Write(next); !w) {
      if (w.code() == StatusCode::kEstop) {
        r.cancelled = true;
        return r;
      }
      r.status = WithFailedStop(w, arm.EmergencyStop());
      return r;
    }
    if (on_tick) on_tick(next);
  }
  return r;
}

}  // namespace bc
