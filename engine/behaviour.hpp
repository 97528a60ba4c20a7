#pragma once
// How a policy moved during a trial, measured from its step log. These test
// the paper's qualitative claims rather than the success rule: delta makes
// smaller, consistent moves; position makes larger moves and overshoots
// before correcting; at intermediate placements position heads for one of
// the demonstrated configurations. Pure functions of the steps.
#include <optional>
#include <vector>

#include "engine/records.hpp"
#include "engine/trial_rules.hpp"

namespace bc {

/// A base velocity below this (rad per tick) is "still": jitter of a held
/// servo does not count as a change of direction.
inline constexpr double kBaseStillRadPerTick = 0.002;

/// Metrics of a step log (empty when there are no steps).
std::optional<BehaviourMetrics> MeasureBehaviour(const std::vector<TrialStep>& steps,
                                                 const SuccessRule& rule = {});

/// Where a final base angle lies between the two demonstrated end
/// configurations: 0 at the left demos' mean final base, 1 at the right's,
/// linear in between and beyond. Empty when the two coincide.
std::optional<double> BetweenDemonstrated(double final_base_rad, double left_end_rad,
                                          double right_end_rad);

}  // namespace bc
