#pragma once
// The scripted expert: drives the simulated arm the way a person with a
// gamepad would. It looks at the plant (the sim's ground truth, seen a few
// ticks late), turns the base and pitches the wrist with ramped, bounded stick
// speeds until the plant is centred, holds still, closes the gripper once and
// presses Stop about a second later. Reaction delay, gains, top speeds, hold
// and stop times are drawn from the seed, so demos differ the way people do.
#include <array>
#include <cstdint>
#include <string>

#include "drivers/sim/sim_world.hpp"
#include "engine/nn/rng.hpp"
#include "engine/teleop.hpp"

namespace bc::sim {

/// The expert's per-episode habits (drawn from the seed, stored in Describe()).
struct ExpertStyle {
  int reaction_ticks = 2;      ///< how stale the view it reacts to is, ticks
  double gain = 2.0;           ///< stick speed per angle error, 1/s
  double base_max = 0.8;       ///< rad/s
  double wrist_max = 0.6;      ///< rad/s
  double accel = 4.0;          ///< stick ramp, rad/s^2
  double speed_jitter = 0.08;  ///< relative, per tick
  int hold_ticks = 7;          ///< still and centred this long before closing
  double close_speed = 2.8;    ///< gripper, rad/s
  int stop_ticks = 10;         ///< ticks after the closure before Stop
  static ExpertStyle FromSeed(std::uint64_t seed);
};

class ExpertTeleop final : public Teleop {
 public:
  enum class Phase { kCentre, kHold, kClose, kAfterClose, kDone };

  /// `world` must outlive the expert; it is only read.
  ExpertTeleop(const SimWorld& world, std::uint64_t seed);
  /// One tick's stick velocities (rad/s) and buttons. Never allocates or blocks.
  Status Poll(TeleopCommand& out) override;
  std::string Describe() const override;
  Phase phase() const { return phase_; }
  const ExpertStyle& style() const { return style_; }

 private:
  static constexpr int kMemory = 8;  ///< ticks of remembered views (> reaction_ticks)
  double Ramp(double current, double target) const;

  const SimWorld& world_;
  ExpertStyle style_;
  nn::Rng rng_;
  std::array<GroundTruth, kMemory> seen_{};
  long tick_ = 0;
  Phase phase_ = Phase::kCentre;
  int phase_ticks_ = 0;
  Joints stick_{};  ///< the velocities commanded last tick, rad/s
};

}  // namespace bc::sim
