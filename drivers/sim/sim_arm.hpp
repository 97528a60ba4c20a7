#pragma once
// A simulated AL5D in two layers, as the real one is built:
// - the servo board (SSC-32U): each command becomes a timed group move, the
//   pulse ramping linearly from where it is to the target over the move time
//   (drivers/ssc32 sends T = one tick). Read() returns this pulse, because the
//   real board's query returns the pulse it outputs, not the horn's angle.
// - the hobby servos: each horn follows its pulse one PWM frame late, as a
//   rate-limited, under-damped second-order system with a deadband, so it lags
//   a moving command, overshoots a little when the command stops and comes to
//   rest anywhere within half the deadband of it. The camera and the ground
//   truth see the horns (Current()).
// Time comes from the Clock; the state between commands is a pure function of
// the time since the last command (integrated in 1 ms steps until the horns
// are at rest), so reading it never mutates anything.
#include <cstdint>
#include <numbers>
#include <string>

#include "engine/arm.hpp"
#include "engine/clock.hpp"

namespace bc::sim {

/// ~60 deg in 0.2 s, a standard hobby servo at no load, rad/s.
inline constexpr double kServoRateRadPerS = (60.0 * std::numbers::pi / 180.0) / 0.2;

/// The servos and the board; docs/simulator.md gives where each value comes from.
struct ServoModel {
  double rate_rad_per_s = kServoRateRadPerS;  ///< top horn speed
  double natural_hz = 5.0;                    ///< small-signal bandwidth under the arm's load
  double damping = 0.55;                      ///< damping ratio (< 1: overshoots)
  double deadband_rad = 0.0126;               ///< 8 us of pulse at 11.1 us/deg
  int frame_ms = 20;                          ///< PWM frame: the horn sees a pulse this late
  int move_ms = 100;                          ///< the board's group-move time T (one tick)

  /// Horns that follow the pulse exactly and at once (no lag, overshoot or
  /// deadband), still rate-limited: for tests of geometry and control logic.
  static ServoModel Ideal();
};

class SimArm final : public Arm {
 public:
  /// Starts at rest at `start` (radians, clamped to `limits`); each horn rests
  /// `rest_offset` from its pulse (within half the deadband: where a servo
  /// settles after homing). `clock` must outlive the arm.
  SimArm(const Clock& clock, const Joints& start, const JointLimits& limits = kAl5dLimits,
         const ServoModel& servo = {}, const Joints& rest_offset = {});

  /// The board's pulses now, as angles (what the real board reports).
  Status Read(Joints& out) override;
  /// Clamps `target` to [lo, hi]; a non-finite component keeps that joint's target.
  /// The board ramps the pulses over the servo model's move_ms.
  Status Write(const Joints& target) override;
  /// The same over `move_ms` (0: the pulses jump, as the board's untimed and
  /// first moves do; the horns still follow at their own rate). For a board
  /// behind a wire (drivers/rehearsal), whose moves carry their own T.
  Status Write(const Joints& target, int move_ms);
  /// Holds the pulses where they are now; the horns settle on them.
  Status EmergencyStop() override;
  const JointLimits& Limits() const override { return limits_; }
  std::string Describe() const override;

  /// Horn angles now (radians): what the camera sees.
  Joints Current() const { return HornAt(clock_.NowMs()).q; }
  /// Horn angles at `ms` (clamped to no earlier than the last command).
  Joints CurrentAt(std::int64_t ms) const { return HornAt(ms).q; }
  /// Horn speeds now (rad/s, signed).
  Joints Speeds() const { return HornAt(clock_.NowMs()).v; }
  /// The board's pulses now, as angles.
  Joints Pulses() const { return PulseAt(move_, clock_.NowMs()); }
  const Joints& Target() const { return move_.to; }
  const ServoModel& servo() const { return servo_; }

 private:
  /// One group move of the board: from `from` at `ms`, linear to `to` in move_ms.
  struct Move {
    Joints from{}, to{};
    std::int64_t ms = 0;
    int len_ms = 0;  ///< the ramp's length
  };
  struct Horns {
    Joints q{}, v{};
  };
  double PulseOf(const Move& m, int joint, std::int64_t ms) const;
  Joints PulseAt(const Move& m, std::int64_t ms) const;
  Horns HornAt(std::int64_t ms) const;
  void Retarget(const Joints& to, int move_ms);

  const Clock& clock_;
  JointLimits limits_;
  ServoModel servo_;
  Move previous_, move_;  ///< the horns still see the previous move for one PWM frame
  Horns horns_;           ///< at move_.ms
};

}  // namespace bc::sim
