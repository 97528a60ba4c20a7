#pragma once
#include "engine/types.hpp"

namespace bc {

/// The one place every arm command passes through (real and sim alike):
/// limit the change from `current` to `limits.max_step` per joint, then clamp
/// to [lo, hi]. A non-finite target component holds that joint at `current`.
/// Radians in, radians out. Never allocates.
Joints SafetyClamp(const Joints& target, const Joints& current, const JointLimits& limits);

/// True when every component is finite.
bool AllFinite(const Joints& j);

}  // namespace bc
