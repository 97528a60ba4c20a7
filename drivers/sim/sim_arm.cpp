#include "drivers/sim/sim_arm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bc::sim {
namespace {
Joints ClampToLimits(const Joints& q, const JointLimits& l) {
  Joints out{};
  for (int j = 0; j < kJointCount; ++j) out[j] = std::clamp(q[j], l.lo[j], l.hi[j]);
  return out;
}
}  // namespace

SimArm::SimArm(const Clock& clock, const Joints& start, const JointLimits& limits,
               double rate_rad_per_s)
    : clock_(clock),
      limits_(limits),
      rate_(rate_rad_per_s),
      from_(ClampToLimits(start, limits)),
      from_ms_(clock.NowMs()),
      target_(from_) {}

Joints SimArm::PositionAt(std::int64_t now_ms) const {
  const double travel =
      rate_ * static_cast<double>(std::max<std::int64_t>(0, now_ms - from_ms_)) / 1000.0;
  Joints q{};
  for (int j = 0; j < kJointCount; ++j) {
    q[j] = from_[j] + std::clamp(target_[j] - from_[j], -travel, travel);
  }
  return q;
}

Joints SimArm::Speeds() const {
  const Joints q = Current();
  Joints v{};
  for (int j = 0; j < kJointCount; ++j) {
    const double left = target_[j] - q[j];
    v[j] = std::abs(left) > 1e-12 ? std::copysign(rate_, left) : 0.0;
  }
  return v;
}

Status SimArm::Read(Joints& out) {
  out = Current();
  return Status::Ok();
}

Status SimArm::Write(const Joints& target) {
  const std::int64_t now = clock_.NowMs();
  from_ = PositionAt(now);
  from_ms_ = now;
  for (int j = 0; j < kJointCount; ++j) {
    if (std::isfinite(target[j])) {
      target_[j] = std::clamp(target[j], limits_.lo[j], limits_.hi[j]);
    }
  }
  return Status::Ok();
}

Status SimArm::EmergencyStop() {
  const std::int64_t now = clock_.NowMs();
  from_ = PositionAt(now);
  from_ms_ = now;
  target_ = from_;
  return Status::Ok();
}

std::string SimArm::Describe() const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "sim AL5D (servo slew %.2f rad/s)", rate_);
  return buf;
}

}  // namespace bc::sim
