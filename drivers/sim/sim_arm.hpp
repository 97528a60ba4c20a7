#pragma once
// A simulated AL5D: every joint is a hobby servo that slews toward its last
// commanded position at a bounded rate. Time comes from the Clock, so the
// same arm runs on the wall clock and on the virtual clock. The state between
// commands is a closed-form function of time (linear slew, then hold), so
// reading it never mutates anything.
#include <cstdint>
#include <numbers>
#include <string>

#include "engine/arm.hpp"
#include "engine/clock.hpp"

namespace bc::sim {

/// ~60 deg in 0.2 s, a standard hobby servo at no load, rad/s.
inline constexpr double kServoRateRadPerS = (60.0 * std::numbers::pi / 180.0) / 0.2;

class SimArm final : public Arm {
 public:
  /// Starts at rest at `start` (radians, clamped to `limits`). `clock` must outlive the arm.
  SimArm(const Clock& clock, const Joints& start, const JointLimits& limits = kAl5dLimits,
         double rate_rad_per_s = kServoRateRadPerS);

  Status Read(Joints& out) override;
  /// Clamps `target` to [lo, hi]; a non-finite component keeps that joint's target.
  Status Write(const Joints& target) override;
  Status EmergencyStop() override;
  const JointLimits& Limits() const override { return limits_; }
  std::string Describe() const override;

  /// Servo positions now (radians); what Read returns.
  Joints Current() const { return PositionAt(clock_.NowMs()); }
  /// Servo speeds now (rad/s, signed): the slew rate while moving, else 0.
  Joints Speeds() const;
  const Joints& Target() const { return target_; }

 private:
  Joints PositionAt(std::int64_t now_ms) const;

  const Clock& clock_;
  JointLimits limits_;
  double rate_;
  Joints from_;  ///< positions at from_ms_
  std::int64_t from_ms_;
  Joints target_;
};

}  // namespace bc::sim
