#include "drivers/sim/expert_teleop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/trial_rules.hpp"

namespace bc::sim {
namespace {

constexpr int kBase = 0;
constexpr int kWrist = 3;
constexpr double kCentredPx = 1.5;   ///< what the expert accepts as centred
constexpr double kDeadbandPx = 0.8;  ///< stick released inside this error
constexpr double kMinSpeed = 0.04;   ///< smallest deliberate nudge, rad/s

}  // namespace

ExpertStyle ExpertStyle::FromSeed(std::uint64_t seed) {
  nn::Rng rng(seed ^ 0xe4be47ULL);
  ExpertStyle s;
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

ExpertTeleop::ExpertTeleop(const SimWorld& world, std::uint64_t seed)
    : world_(world), style_(ExpertStyle::FromSeed(seed)), rng_(seed ^ 0x57e3c0ULL) {}

double ExpertTeleop::Ramp(double current, double target) const {
  // A thumb lets go of a stick faster than it pushes it.
  const bool releasing = std::abs(target) < std::abs(current) || target * current < 0;
  const double step = style_.accel * kTickSeconds * (releasing ? 2.0 : 1.0);
  return current + std::clamp(target - current, -step, step);
}

Status ExpertTeleop::Poll(TeleopCommand& out) {
  seen_[tick_ % kMemory] = world_.Truth();
  const long look = std::max(0L, tick_ - style_.reaction_ticks);
  const GroundTruth& view = seen_[look % kMemory];
  ++tick_;
  ++phase_ticks_;
  out = TeleopCommand{};
  const double px_rad = 1.0 / world_.intrinsics().focal_px;

  if (phase_ == Phase::kCentre || phase_ == Phase::kHold) {
    // Off-screen the person still knows which way the plant was: the error
    // saturates at a little beyond the image edge.
    const double ex = std::clamp(view.centre_x, -12.0, kFrameSide + 12.0) - kImageCentrePx;
    const double ey = std::clamp(view.centre_y, -12.0, kFrameSide + 12.0) - kImageCentrePx;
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
    if (still && centred) {
      if (phase_ != Phase::kHold) {
        phase_ = Phase::kHold;
        phase_ticks_ = 0;
      } else if (phase_ticks_ >= style_.hold_ticks) {
        phase_ = Phase::kClose;
        phase_ticks_ = 0;
      }
    } else {
      phase_ = Phase::kCentre;
    }
  }
  if (phase_ == Phase::kClose) {
    stick_ = Joints{};
    const double g = world_.arm().Current()[kGripper];
    if (g >= kGripperClosed - 1e-6) {
      phase_ = Phase::kAfterClose;
      phase_ticks_ = 0;
    } else {
      // Squeeze until closed, landing on kGripperClosed rather than past it.
      stick_[kGripper] = std::min(style_.close_speed, (kGripperClosed - g) / kTickSeconds);
    }
  }
  if (phase_ == Phase::kAfterClose) {
    stick_ = Joints{};
    if (phase_ticks_ >= style_.stop_ticks) phase_ = Phase::kDone;
  }
  if (phase_ == Phase::kDone) {
    stick_ = Joints{};
    out.buttons = kButtonStop;
  }
  out.velocity = stick_;
  return Status::Ok();
}

std::string ExpertTeleop::Describe() const {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "sim expert (reaction %d ticks, gain %.2f/s, base %.2f rad/s, wrist %.2f rad/s, "
                "hold %d ticks)",
                style_.reaction_ticks, style_.gain, style_.base_max, style_.wrist_max,
                style_.hold_ticks);
  return buf;
}

}  // namespace bc::sim
