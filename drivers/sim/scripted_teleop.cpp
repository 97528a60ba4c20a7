#include "drivers/sim/scripted_teleop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/trial_rules.hpp"

namespace bc::sim {
namespace {

constexpr int kBase = 0;
constexpr int kWrist = 3;
constexpr double kDeadbandPx = 0.8;  ///< stick released inside this error
constexpr double kMinSpeed = 0.04;   ///< smallest deliberate nudge, rad/s
constexpr double kSeenPx = 12.0;     ///< off-screen, the error saturates this far past the edge

}  // namespace

ScriptedStyle ScriptedStyle::FromSeed(std::uint64_t seed) {
  nn::Rng rng(seed ^ 0xe4be47ULL);
  ScriptedStyle s;
  s.reaction_ticks = static_cast<int>(rng.UniformInt(1, 3));
  s.gain = rng.Uniform(1.1, 1.6);
  s.base_max = rng.Uniform(0.65, 0.95);
  s.wrist_max = rng.Uniform(0.45, 0.7);
  s.accel = rng.Uniform(3.0, 5.0);
  s.speed_jitter = rng.Uniform(0.04, 0.1);
  s.hold_ticks = static_cast<int>(rng.UniformInt(5, 10));
  s.close_speed = rng.Uniform(2.4, 3.0);
  s.stop_ticks = static_cast<int>(rng.UniformInt(9, 12));
  return s;
}

ScriptedTeleop::ScriptedTeleop(const SimWorld& world, std::uint64_t seed)
    : world_(world), style_(ScriptedStyle::FromSeed(seed)), rng_(seed ^ 0x57e3c0ULL) {}

double ScriptedTeleop::Ramp(double current, double target) const {
  // Releasing a stick is faster than pushing it.
  const bool releasing = std::abs(target) < std::abs(current) || target * current < 0;
  const double step = style_.accel * kTickSeconds * (releasing ? 2.0 : 1.0);
  return current + std::clamp(target - current, -step, step);
}

Status ScriptedTeleop::Poll(TeleopCommand& out) {
  seen_[tick_ % kMemory] = world_.Truth();
  const long look = std::max(0L, tick_ - style_.reaction_ticks);
  const GroundTruth& view = seen_[look % kMemory];
  ++tick_;
  phases_.Tick();
  out = TeleopCommand{};
  const double px_rad = 1.0 / world_.intrinsics().focal_px;

  if (phases_.Centring()) {
    const double ex = std::clamp(view.centre_x, -kSeenPx, kFrameSide + kSeenPx) - kImageCentrePx;
    const double ey = std::clamp(view.centre_y, -kSeenPx, kFrameSide + kSeenPx) - kImageCentrePx;
    auto want = [&](double err_px, double vmax, double sign) {
      if (std::abs(err_px) < kDeadbandPx) return 0.0;
      const double jitter = 1.0 + rng_.Uniform(-style_.speed_jitter, style_.speed_jitter);
      const double v = std::max(kMinSpeed, style_.gain * std::abs(err_px) * px_rad) * jitter;
      return sign * std::copysign(std::min(v, vmax), err_px);
    };
    // Plant right of centre -> turn right (base -); below centre -> pitch down (wrist +).
    stick_[kBase] = Ramp(stick_[kBase], want(ex, style_.base_max, -1.0));
    stick_[kWrist] = Ramp(stick_[kWrist], want(ey, style_.wrist_max, +1.0));
    const bool still = stick_[kBase] == 0.0 && stick_[kWrist] == 0.0;
    const bool centred =
        std::abs(ex) < kCentredPx && std::abs(ey) < kCentredPx && view.visible >= 0.95;
    phases_.Centre(still && centred, style_.hold_ticks);
  }
  if (phase() == Phase::kClose) {
    stick_ = Joints{};
    // The board's pulse: a controller knows what it commanded (the horn may
    // stop inside its deadband short of it).
    const double g = world_.arm().Pulses()[kGripper];
    if (g >= kGripperClosed - 1e-3) {
      phases_.Shut();
    } else {
      // Squeeze until closed, landing on kGripperClosed rather than past it.
      stick_[kGripper] = std::min(style_.close_speed, (kGripperClosed - g) / kTickSeconds);
    }
  }
  if (phase() == Phase::kAfterClose || phase() == Phase::kDone) {
    stick_ = Joints{};
    if (phases_.Stop(style_.stop_ticks)) out.buttons = kButtonStop;
  }
  out.velocity = stick_;
  return Status::Ok();
}

std::string ScriptedTeleop::Describe() const {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "sim scripted expert (reaction %d ticks, gain %.2f/s, base %.2f rad/s, wrist %.2f "
                "rad/s, hold %d ticks)",
                style_.reaction_ticks, style_.gain, style_.base_max, style_.wrist_max,
                style_.hold_ticks);
  return buf;
}

}  // namespace bc::sim
