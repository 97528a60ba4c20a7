#include "engine/safety.hpp"

#include <algorithm>
#include <cmath>

namespace bc {

Joints SafetyClamp(const Joints& target, const Joints& current, const JointLimits& limits) {
  Joints out{};
  for (int j = 0; j < kJointCount; ++j) {
    const double cur = std::isfinite(current[j]) ? current[j] : 0.5 * (limits.lo[j] + limits.hi[j]);
    double t = std::isfinite(target[j]) ? target[j] : cur;
    t = std::clamp(t, cur - limits.max_step[j], cur + limits.max_step[j]);
    out[j] = std::clamp(t, limits.lo[j], limits.hi[j]);
  }
  return out;
}

bool AllFinite(const Joints& j) {
  return std::all_of(j.begin(), j.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace bc
