#include "drivers/sim/expert_teleop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivers/joystick/joystick_config.hpp"
#include "drivers/joystick/joystick_teleop.hpp"
#include "engine/trial_rules.hpp"

namespace bc::sim {
namespace {

using joystick::ApplyDeadzone;
using joystick::JoystickConfig;

constexpr int kShoulder = 1;
constexpr int kWrist = 3;
constexpr double kPushAbovePx = 8.0;  ///< farther than two full-stick taps reach: push
constexpr double kThumbStep = 0.5;    ///< deflection a thumb adds in one tick (~0.2 s to full)
constexpr double kMinPush = 0.25;     ///< a push clears the deadzone by at least this much
constexpr double kTapMargin = 0.03;   ///< a deliberate tap clears the deadzone by this much
constexpr double kArmCoastS =
    0.15;  ///< the arm runs on after the stick is let go: a tick, and the horns' lag
constexpr double kMaxLead = 1.6;                     ///< letting go this early always stops short
constexpr double kLeadLearn = 0.3;                   ///< earlier release after each overshoot seen
constexpr double kShutSeen = kGripperClosed - 0.02;  ///< the jaws look shut

const JoystickConfig& Gamepad() {
  static const JoystickConfig config;  // the station's Xbox defaults
  return config;
}

}  // namespace

const Joints& ExpertTeleop::FullStick() { return Gamepad().speed_rad_s; }
double ExpertTeleop::Deadzone() { return Gamepad().deadzone; }

ExpertStyle ExpertStyle::FromSeed(std::uint64_t seed) {
  nn::Rng rng(seed ^ 0xe4be47ULL);
  ExpertStyle s;
  s.reaction_ticks = static_cast<int>(rng.UniformInt(2, 3));
  s.push = rng.Uniform(0.7, 1.0);
  s.push_s = rng.Uniform(0.4, 0.8);
  s.lead = rng.Uniform(0.8, 1.4);
  s.tap_share = rng.Uniform(0.5, 0.9);
  s.tap_ticks = static_cast<int>(rng.UniformInt(1, 2));
  s.motor_noise = rng.Uniform(0.1, 0.2);
  s.accept_px = rng.Uniform(1.5, 3.0);
  s.wrong_start = rng.Uniform() < 0.1;
  if (rng.Uniform() < 0.3) {
    s.nudge_joint = static_cast<int>(rng.UniformInt(kShoulder, kShoulder + 1));
    s.nudge_tick = static_cast<int>(rng.UniformInt(2, 12));
    s.nudge_ticks = static_cast<int>(rng.UniformInt(2, 4));
    s.nudge_push = (rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(0.3, 0.6);
  }
  // Deciding "that is centred" is a choice reaction: right-skewed, median 0.35 s.
  const double hold = std::exp(rng.Normal(std::log(3.5), 0.45));
  s.hold_ticks = std::clamp(static_cast<int>(std::lround(hold)), 1, 12);
  s.trigger = rng.Uniform(0.8, 1.0);
  s.stop_ticks = static_cast<int>(rng.UniformInt(6, 14));
  return s;
}

ExpertTeleop::ExpertTeleop(const SimWorld& world, std::uint64_t seed)
    : world_(world), style_(ExpertStyle::FromSeed(seed)), rng_(seed ^ 0x57e3c0ULL) {
  base_.lead = wrist_.lead = style_.lead;
}

double ExpertTeleop::Noisy(double deflection) {
  // Motor noise grows with the size of the command (signal-dependent noise).
  return std::clamp(deflection * (1.0 + rng_.Normal(0.0, style_.motor_noise)), -1.0, 1.0);
}

double ExpertTeleop::Drive(Axis& axis, double err_px, int joint) {
  using Mode = Axis::Mode;
  const double focal = world_.intrinsics().focal_px;
  const double full = FullStick()[joint];
  const double sign = err_px >= 0 ? 1.0 : -1.0;
  const double reaction_s = style_.reaction_ticks * kTickSeconds;
  ++axis.ticks;
  auto enter = [&](Mode m) {
    axis.mode = m;
    axis.ticks = 0;
  };
  if (axis.mode == Mode::kIdle) {
    if (std::abs(err_px) > kPushAbovePx) {
      // A push is planned at its start (a ballistic primary movement): as
      // hard as the distance asks for, closing it in about push_s, up to the
      // habitual push and never as faint as a tap.
      const double asked = std::abs(err_px) / focal / style_.push_s / full;
      axis.push =
          std::clamp(Deadzone() + (1.0 - Deadzone()) * asked, Deadzone() + kMinPush, style_.push);
      enter(Mode::kPush);
    } else if (std::abs(err_px) > style_.accept_px) {
      enter(Mode::kTap);
    }
  }
  switch (axis.mode) {
    case Mode::kIdle:
      axis.deflection = 0.0;
      break;
    case Mode::kPush: {
      // The first push of a wrong start is a tentative half push the other
      // way, held until the view shows the plant moving off (a reaction time).
      const bool wrong = style_.wrong_start && joint == kBase && !axis.pushed &&
                         axis.ticks < style_.reaction_ticks;
      const double want = Noisy(wrong ? -sign * axis.push / 2.0 : sign * axis.push);
      axis.deflection += std::clamp(want - axis.deflection, -kThumbStep, kThumbStep);
      // Let go when the plant looks about as far off as the arm will coast
      // before the eye catches up, or as soon as it is seen past the centre.
      const double speed =
          full * ApplyDeadzone(std::abs(axis.deflection), Deadzone()) * focal;  // px/s
      const double coast_px = axis.lead * speed * (reaction_s + kArmCoastS);
      const bool past = axis.deflection * err_px < 0.0 && !wrong;
      if (!wrong && (std::abs(err_px) <= coast_px || past)) {
        // Seen past the centre: next time let go earlier.
        if (past) axis.lead = std::min(kMaxLead, axis.lead + kLeadLearn);
        axis.pushed = true;
        axis.deflection = 0.0;  // the stick springs back
        enter(Mode::kWatch);
      }
      break;
    }
    case Mode::kTap: {
      if (axis.ticks >= style_.tap_ticks) {
        axis.deflection = 0.0;
        enter(Mode::kWatch);
        break;
      }
      // Enough stick to cover most of the error in this tap, as a person
      // who knows the stick's feel would judge it.
      const double rad_s =
          style_.tap_share * std::abs(err_px) / focal / (style_.tap_ticks * kTickSeconds);
      const double d = Deadzone() + kTapMargin + (1.0 - Deadzone()) * rad_s / full;
      axis.deflection = sign * std::clamp(std::abs(Noisy(d)), Deadzone() + kTapMargin, 1.0);
      break;
    }
    case Mode::kWatch:
      axis.deflection = 0.0;
      if (axis.ticks >= style_.reaction_ticks) enter(Mode::kIdle);
      break;
  }
  return full * ApplyDeadzone(axis.deflection, Deadzone());
}

bool ExpertTeleop::Idle() const {
  // Still, and for long enough that the view they judge by shows it.
  return base_.mode == Axis::Mode::kIdle && wrist_.mode == Axis::Mode::kIdle &&
         tick_ - last_move_tick_ > style_.reaction_ticks;
}

Status ExpertTeleop::Poll(TeleopCommand& out) {
  seen_[tick_ % kMemory] = {world_.Truth(), world_.arm().Current()[kGripper]};
  const long look = std::max(0L, tick_ - style_.reaction_ticks);
  const Seen& view = seen_[look % kMemory];
  ++tick_;
  phases_.Tick();
  out = TeleopCommand{};

  // Off-screen the person still knows which way the plant was: the error
  // saturates at a little beyond the image edge.
  const double ex = std::clamp(view.truth.centre_x, -12.0, kFrameSide + 12.0) - kImageCentrePx;
  const double ey = std::clamp(view.truth.centre_y, -12.0, kFrameSide + 12.0) - kImageCentrePx;
  if (phases_.Centring()) {
    // Plant right of centre -> turn right (base -); below centre -> pitch down (wrist +).
    out.velocity[kBase] = Drive(base_, -ex, kBase);
    out.velocity[kWrist] = Drive(wrist_, ey, kWrist);
    if (style_.nudge_joint >= 0 && tick_ > style_.nudge_tick &&
        tick_ <= style_.nudge_tick + style_.nudge_ticks && phase() == Phase::kCentre) {
      out.velocity[style_.nudge_joint] =
          FullStick()[style_.nudge_joint] * ApplyDeadzone(style_.nudge_push, Deadzone());
    }
    for (double v : out.velocity) {
      if (v != 0.0) last_move_tick_ = tick_;
    }
    const bool centred = std::abs(ex) <= style_.accept_px && std::abs(ey) <= style_.accept_px &&
                         view.truth.visible >= 0.95;
    phases_.Centre(Idle() && centred, style_.hold_ticks);
  }
  if (phase() == Phase::kClose) {
    out.velocity = Joints{};
    if (view.gripper >= kShutSeen) {
      phases_.Shut();
    } else {
      out.velocity[kGripper] =
          FullStick()[kGripper] * ApplyDeadzone(Noisy(style_.trigger), Deadzone());
    }
  }
  if (phase() == Phase::kAfterClose || phase() == Phase::kDone) {
    out.velocity = Joints{};
    if (phases_.Stop(style_.stop_ticks)) out.buttons = kButtonStop;
  }
  return Status::Ok();
}

std::string ExpertTeleop::Describe() const {
  char buf[240];
  std::snprintf(buf, sizeof buf,
                "sim operator (reaction %d ticks, push %.2f, lead %.2f, taps of %d, accepts "
                "%.1f px, hold %d ticks%s%s)",
                style_.reaction_ticks, style_.push, style_.lead, style_.tap_ticks, style_.accept_px,
                style_.hold_ticks, style_.wrong_start ? ", wrong start" : "",
                style_.nudge_joint == kShoulder ? ", shoulder"
                : style_.nudge_joint > 0        ? ", elbow"
                                                : "");
  return buf;
}

}  // namespace bc::sim
