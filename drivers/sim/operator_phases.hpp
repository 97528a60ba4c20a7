#pragma once
// How a simulated operator's demo ends, the same for the human-like operator
// and the scripted expert: centre the plant; once it looks centred and the
// sticks are still, hold for a while; close the gripper once; some ticks
// after the jaws are shut, press Stop, and keep pressing it.
namespace bc::sim {

class OperatorPhases {
 public:
  enum class Phase { kCentre, kHold, kClose, kAfterClose, kDone };

  Phase phase() const { return phase_; }
  bool Centring() const { return phase_ == Phase::kCentre || phase_ == Phase::kHold; }
  /// Once per tick, before the phase is looked at.
  void Tick() { ++ticks_; }
  /// While centring: `ready` (centred and still) starts the hold, which
  /// turns into closing after `hold_ticks`; not ready starts centring again.
  void Centre(bool ready, int hold_ticks) {
    if (!ready) {
      phase_ = Phase::kCentre;
    } else if (phase_ != Phase::kHold) {
      Enter(Phase::kHold);
    } else if (ticks_ >= hold_ticks) {
      Enter(Phase::kClose);
    }
  }
  /// While closing: the jaws are shut.
  void Shut() { Enter(Phase::kAfterClose); }
  /// After the closure: true once Stop is pressed (`stop_ticks` after it, for good).
  bool Stop(int stop_ticks) {
    if (phase_ == Phase::kAfterClose && ticks_ >= stop_ticks) phase_ = Phase::kDone;
    return phase_ == Phase::kDone;
  }

 private:
  void Enter(Phase p) {
    phase_ = p;
    ticks_ = 0;
  }
  Phase phase_ = Phase::kCentre;
  int ticks_ = 0;
};

}  // namespace bc::sim
