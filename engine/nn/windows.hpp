#pragma once
// Training windows over demos (DESIGN.md): a window ends at frame t, t = 0 ..
// T-2, and holds frames t-H+1 .. t, the indices below 0 repeating frame 0 (the
// start padding). Its target is a[t+1] - a[t] (delta) or a[t+1] (position),
// standardised per joint with training-set statistics.
#include <cstdint>
#include <span>
#include <vector>

#include "engine/records.hpp"
#include "engine/types.hpp"

namespace bc::nn {

/// A demo as the trainer sees it; joints[t] is a[t] in radians, one per frame.
struct DemoData {
  std::int64_t id = 0;
  double offset = 0.0;  ///< placement, < 0 = left (records.hpp PlacementLabel)
  std::vector<Frame> frames;
  std::vector<Joints> joints;
};

/// Standard deviations below this (radians) are raised to it, so a joint that
/// never moves in the training set (often wrist_rotate) does not blow up.
inline constexpr double kStdFloor = 1e-3;

struct WindowRef {
  int demo = 0;  ///< index into the demo list
  int t = 0;     ///< last frame of the window
};

inline int WindowCount(const DemoData& d) {
  return d.frames.size() < 2 ? 0 : int(d.frames.size()) - 1;
}
/// Frame index of step s (0 = oldest) of the window ending at t.
inline int WindowFrame(int t, int s, int history) {
  return t - history + 1 + s < 0 ? 0 : t - history + 1 + s;
}

/// Raw (unstandardised) target of the window ending at t, radians.
Joints WindowTarget(const DemoData& d, int t, ActionRep rep);
/// Per-joint mean and std (floored at kStdFloor) of all windows' targets.
/// Throws std::invalid_argument when there are no windows.
Normalisation FitNormalisation(std::span<const DemoData* const> demos, ActionRep rep);
/// Joint-position prediction a[t+1] from a standardised output y.
Joints ToJointPosition(const float* y, const Normalisation& n, ActionRep rep,
                       const Joints& current);

/// One batch chunk: windows whose distinct frames are encoded once. Vectors
/// keep their capacity, so rebuilding a chunk of the same size allocates
/// nothing after the first time.
struct Chunk {
  std::vector<WindowRef> windows;
  std::vector<const std::uint8_t*> frames;  ///< distinct frames, pool order
  std::vector<int> idx;                     ///< [H * windows], t-major pool columns
  std::vector<std::int64_t> keys;           ///< (demo, frame) of each pool column
};

/// Fills `out` for `windows`, de-duplicating frames shared between them.
void BuildChunk(std::span<const DemoData* const> demos, std::span<const WindowRef> windows,
                int history, Chunk& out);

}  // namespace bc::nn
