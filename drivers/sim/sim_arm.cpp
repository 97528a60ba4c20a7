#include "drivers/sim/sim_arm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bc::sim {
namespace {

constexpr double kStepS = 0.001;           ///< horn integration step
constexpr double kRestSpeed = 1e-6;        ///< rad/s: below this, inside the deadband, at rest
constexpr std::int64_t kMaxSteps = 60000;  ///< a minute: every horn is long at rest by then

Joints ClampToLimits(const Joints& q, const JointLimits& l) {
  Joints out{};
  for (int j = 0; j < kJointCount; ++j) out[j] = std::clamp(q[j], l.lo[j], l.hi[j]);
  return out;
}

/// The servo's drive: nothing inside half the deadband, the error beyond it outside.
double Deadband(double error, double half) {
  if (std::abs(error) <= half) return 0.0;
  return error - std::copysign(half, error);
}

}  // namespace

ServoModel ServoModel::Ideal() {
  ServoModel s;
  s.natural_hz = 0.0;  // 0: the horn is the pulse
  s.damping = 1.0;
  s.deadband_rad = 0.0;
  s.frame_ms = 0;
  return s;
}

SimArm::SimArm(const Clock& clock, const Joints& start, const JointLimits& limits,
               const ServoModel& servo, const Joints& rest_offset)
    : clock_(clock), limits_(limits), servo_(servo) {
  const Joints q = ClampToLimits(start, limits);
  move_ = {q, q, clock.NowMs(), servo_.move_ms};
  previous_ = move_;
  for (int j = 0; j < kJointCount; ++j) {
    const double half = servo_.deadband_rad / 2.0;
    horns_.q[j] =
        std::clamp(q[j] + std::clamp(rest_offset[j], -half, half), limits.lo[j], limits.hi[j]);
  }
}

double SimArm::PulseOf(const Move& m, int j, std::int64_t ms) const {
  const double f =
      m.len_ms <= 0
          ? 1.0
          : std::clamp(static_cast<double>(ms - m.ms) / static_cast<double>(m.len_ms), 0.0, 1.0);
  return m.from[j] + (m.to[j] - m.from[j]) * f;
}

Joints SimArm::PulseAt(const Move& m, std::int64_t ms) const {
  Joints p{};
  for (int j = 0; j < kJointCount; ++j) p[j] = PulseOf(m, j, ms);
  return p;
}

SimArm::Horns SimArm::HornAt(std::int64_t ms) const {
  const std::int64_t steps = std::min(kMaxSteps, std::max<std::int64_t>(0, ms - move_.ms));
  if (servo_.natural_hz <= 0.0) {
    // Ideal horns: the pulse itself, at the ramp's speed.
    Horns h;
    h.q = PulseAt(move_, move_.ms + steps);
    const bool ramping = steps < move_.len_ms;
    for (int j = 0; j < kJointCount; ++j) {
      h.v[j] = ramping ? (move_.to[j] - move_.from[j]) * 1000.0 / move_.len_ms : 0.0;
    }
    return h;
  }
  const double wn = 2.0 * std::numbers::pi * servo_.natural_hz;
  const double k = wn * wn, c = 2.0 * servo_.damping * wn, half = servo_.deadband_rad / 2.0;
  Horns h = horns_;
  for (int j = 0; j < kJointCount; ++j) {
    double q = h.q[j], v = h.v[j];
    for (std::int64_t s = 1; s <= steps; ++s) {
      // The horn sees the pulse of one PWM frame ago: the previous move's
      // during the first frame after a command.
      const std::int64_t seen = move_.ms + s - servo_.frame_ms;
      const Move& m = seen >= move_.ms ? move_ : previous_;
      const double u = PulseOf(m, j, seen);
      const double drive = Deadband(u - q, half);
      const bool input_settled = seen >= move_.ms + move_.len_ms;
      if (input_settled && drive == 0.0 && std::abs(v) < kRestSpeed) {
        v = 0.0;
        break;  // at rest: nothing changes from here on
      }
      v = std::clamp(v + (k * drive - c * v) * kStepS, -servo_.rate_rad_per_s,
                     servo_.rate_rad_per_s);
      q += v * kStepS;
      if (q < limits_.lo[j] || q > limits_.hi[j]) {  // the end stop
        q = std::clamp(q, limits_.lo[j], limits_.hi[j]);
        v = 0.0;
      }
    }
    h.q[j] = q;
    h.v[j] = v;
  }
  return h;
}

void SimArm::Retarget(const Joints& to, int move_ms) {
  const std::int64_t now = clock_.NowMs();
  horns_ = HornAt(now);
  const Joints here = PulseAt(move_, now);
  // For one PWM frame the horns still see the move being replaced.
  previous_ = move_;
  move_ = {here, to, now, std::max(0, move_ms)};
}

Status SimArm::Read(Joints& out) {
  out = Pulses();
  return Status::Ok();
}

Status SimArm::Write(const Joints& target) { return Write(target, servo_.move_ms); }

Status SimArm::Write(const Joints& target, int move_ms) {
  Joints to = move_.to;
  for (int j = 0; j < kJointCount; ++j) {
    if (std::isfinite(target[j])) to[j] = std::clamp(target[j], limits_.lo[j], limits_.hi[j]);
  }
  Retarget(to, move_ms);
  return Status::Ok();
}

Status SimArm::EmergencyStop() {
  Retarget(PulseAt(move_, clock_.NowMs()), servo_.move_ms);
  return Status::Ok();
}

std::string SimArm::Describe() const {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "sim AL5D (servos %.2f rad/s, %.1f Hz, damping %.2f, deadband %.4f rad)",
                servo_.rate_rad_per_s, servo_.natural_hz, servo_.damping, servo_.deadband_rad);
  return buf;
}

}  // namespace bc::sim
