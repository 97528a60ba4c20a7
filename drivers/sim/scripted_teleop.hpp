#pragma once
// The scripted expert the simulator first had (before the human-like
// operator of expert_teleop.hpp), kept as the other arm of the operator
// ablation. A controller, not a person: it looks at the plant (the sim's
// ground truth, a reaction time late), turns the base and pitches the wrist
// at stick speeds proportional to the pixel error, ramped and capped, with no
// gamepad deadzone, overshoot habit or taps. When the plant is centred and
// the sticks are still it holds, closes the gripper once and presses Stop
// about a second later. Reaction, gain, top speeds, ramp, hold and stop times
// are drawn from the seed.
#include <array>
#include <cstdint>
#include <string>

#include "drivers/sim/operator_phases.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/nn/rng.hpp"
#include "engine/teleop.hpp"

namespace bc::sim {

/// The scripted expert's habits for an episode (drawn from the seed, shown by Describe()).
struct ScriptedStyle {
  int reaction_ticks = 2;      ///< how stale the view it reacts to is, ticks
  double gain = 1.3;           ///< stick speed per angle error, 1/s
  double base_max = 0.8;       ///< rad/s
  double wrist_max = 0.6;      ///< rad/s
  double accel = 4.0;          ///< stick ramp, rad/s^2
  double speed_jitter = 0.08;  ///< relative, per tick
  int hold_ticks = 7;          ///< still and centred this long before closing
  double close_speed = 2.8;    ///< gripper, rad/s
  int stop_ticks = 10;         ///< ticks after the closure before Stop
  static ScriptedStyle FromSeed(std::uint64_t seed);
};

class ScriptedTeleop final : public Teleop {
 public:
  using Phase = OperatorPhases::Phase;
  static constexpr double kCentredPx = 1.5;  ///< what it accepts as centred

  /// `world` must outlive the expert; it is only read.
  ScriptedTeleop(const SimWorld& world, std::uint64_t seed);
  /// One tick's stick velocities (rad/s) and buttons. Never allocates or blocks.
  Status Poll(TeleopCommand& out) override;
  std::string Describe() const override;
  Phase phase() const { return phases_.phase(); }
  const ScriptedStyle& style() const { return style_; }

 private:
  static constexpr int kMemory = 8;  ///< ticks of remembered views (> reaction_ticks)
  double Ramp(double current, double target) const;

  const SimWorld& world_;
  ScriptedStyle style_;
  nn::Rng rng_;
  std::array<GroundTruth, kMemory> seen_{};
  long tick_ = 0;
  OperatorPhases phases_;
  Joints stick_{};  ///< the velocities commanded last tick, rad/s
};

}  // namespace bc::sim
