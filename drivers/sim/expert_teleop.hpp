#pragma once
// The simulated operator: a person with the station's gamepad, not a
// controller. They watch the plant (the sim's ground truth, a reaction time
// late), push a stick hard toward it, let go when it looks nearly there (so
// the arm coasts on and sometimes overshoots), then centre it with short taps,
// looking after each one. Now and then the first push goes the wrong way, or
// they lean in with the shoulder or elbow. When it looks centred they wait a
// moment, squeeze the trigger until the jaws are shut, and press Stop a second
// or so later. Their deflections go through the gamepad's own deadzone and
// full-stick speeds (drivers/joystick), so a stick move means what it would on
// the real station. Every habit is drawn from the seed; docs/simulator.md says
// where each range comes from.
#include <array>
#include <cstdint>
#include <string>

#include "drivers/sim/operator_phases.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/nn/rng.hpp"
#include "engine/teleop.hpp"

namespace bc::sim {

/// One operator's habits for an episode (drawn from the seed, shown by Describe()).
struct ExpertStyle {
  int reaction_ticks = 2;     ///< visuomotor delay: the view they act on is this old
  double push = 0.9;          ///< stick deflection for a large error (0..1)
  double push_s = 0.6;        ///< a push is meant to close the error in about this time, s
  double lead = 0.8;          ///< let go this share of the coasting distance early
  double tap_share = 0.7;     ///< share of the error one tap is meant to cover
  int tap_ticks = 1;          ///< how long one tap lasts
  double motor_noise = 0.15;  ///< deflection's standard deviation relative to its size
  double accept_px = 2.0;     ///< what they accept as centred
  bool wrong_start = false;   ///< first push goes the wrong way
  int nudge_joint = -1;       ///< shoulder (1) or elbow (2) used once, or -1
  int nudge_tick = 0;         ///< when
  int nudge_ticks = 0;        ///< for how long
  double nudge_push = 0.0;    ///< signed deflection
  int hold_ticks = 3;         ///< centred and still this long before squeezing
  double trigger = 0.9;       ///< trigger deflection while closing (0..1)
  int stop_ticks = 10;        ///< ticks after the jaws are seen shut before Stop
  static ExpertStyle FromSeed(std::uint64_t seed);
};

class ExpertTeleop final : public Teleop {
 public:
  using Phase = OperatorPhases::Phase;

  /// `world` must outlive the expert; it is only read.
  ExpertTeleop(const SimWorld& world, std::uint64_t seed);
  /// One tick's stick velocities (rad/s) and buttons. Never allocates or blocks.
  Status Poll(TeleopCommand& out) override;
  std::string Describe() const override;
  Phase phase() const { return phases_.phase(); }
  const ExpertStyle& style() const { return style_; }
  /// Full-stick speeds and deadzone of the gamepad the operator holds.
  static const Joints& FullStick();
  static double Deadzone();

 private:
  static constexpr int kMemory = 8;  ///< ticks of remembered views (> reaction_ticks)
  /// One stick axis driven toward the plant: a hard push, coast, then taps.
  struct Axis {
    enum class Mode { kIdle, kPush, kWatch, kTap } mode = Mode::kIdle;
    int ticks = 0;  ///< in this mode
    double deflection = 0.0;
    double push = 0.0;    ///< the deflection planned for this push
    bool pushed = false;  ///< the first push has been made
    double lead = 0.8;    ///< this operator's lead, learnt up after overshoots
  };
  struct Seen {
    GroundTruth truth;
    double gripper = 0.0;
  };
  /// The axis' deflection this tick for an error of `err_px` (signed so that a
  /// positive deflection reduces a positive error).
  double Drive(Axis& axis, double err_px, int joint);
  double Noisy(double deflection);
  bool Idle() const;

  const SimWorld& world_;
  ExpertStyle style_;
  nn::Rng rng_;
  std::array<Seen, kMemory> seen_{};
  long tick_ = 0;
  long last_move_tick_ = 0;  ///< the last tick any stick was off centre
  OperatorPhases phases_;
  Axis base_, wrist_;
};

}  // namespace bc::sim
