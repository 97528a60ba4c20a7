#include "engine/behaviour.hpp"

#include <algorithm>
#include <cmath>

namespace bc {

std::optional<BehaviourMetrics> MeasureBehaviour(const std::vector<TrialStep>& steps,
                                                 const SuccessRule& rule) {
  if (steps.empty()) return std::nullopt;
  BehaviourMetrics m;
  for (const TrialStep& s : steps) {
    if (s.truth && IsCentred(*s.truth, rule)) {
      m.time_to_centre_s = (s.t_ms - steps.front().t_ms) / 1000.0;
      break;
    }
  }
  int last_sign = 0;
  for (std::size_t i = 1; i < steps.size(); ++i) {
    const double v = steps[i].joints[kBase] - steps[i - 1].joints[kBase];
    m.base_path_rad += std::abs(v);
    m.max_base_step_rad = std::max(m.max_base_step_rad, std::abs(v));
    if (std::abs(v) < kBaseStillRadPerTick) continue;
    const int sign = v > 0 ? 1 : -1;
    if (last_sign != 0 && sign != last_sign) ++m.base_overshoots;
    last_sign = sign;
  }
  m.final_base_rad = steps.back().joints[kBase];
  return m;
}

std::optional<double> BetweenDemonstrated(double final_base_rad, double left_end_rad,
                                          double right_end_rad) {
  const double span = right_end_rad - left_end_rad;
  if (std::abs(span) < 1e-6) return std::nullopt;
  return (final_base_rad - left_end_rad) / span;
}

}  // namespace bc
