#pragma once
// Demo-shaped synthetic sequences for benchmarks and tests when no simulator
// data is at hand: a green disc (the "plant") on a white background, seen by
// a camera whose base joint turns toward it; the other joints drift, and the
// gripper closes once at the end. Learnable from the frames alone: the
// disc's image position says where the base still has to turn.
#include <cstdint>

#include "engine/nn/windows.hpp"

namespace bc::nn {

/// `frames` >= 2 ticks; offset in [-1, 1] (< 0 left). Deterministic for seed.
DemoData MakeSyntheticDemo(std::int64_t id, double offset, int frames, std::uint64_t seed);

}  // namespace bc::nn
