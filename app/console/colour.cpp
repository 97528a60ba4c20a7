#include "app/console/colour.hpp"

#include <algorithm>
#include <cstdlib>

namespace bc::app::console {
namespace {
constexpr int kCubeLevels[6] = {0, 95, 135, 175, 215, 255};

int Dist(Rgb a, Rgb b) {
  const int dr = a.r - b.r, dg = a.g - b.g, db = a.b - b.b;
  return dr * dr + dg * dg + db * db;
}

int NearestLevel(int v) {
  int best = 0;
  for (int i = 1; i < 6; ++i) {
    if (std::abs(kCubeLevels[i] - v) < std::abs(kCubeLevels[best] - v)) best = i;
  }
  return best;
}
}  // namespace

Rgb Xterm256Rgb(int index) {
  if (index >= 232) {
    const auto v = static_cast<std::uint8_t>(8 + 10 * (index - 232));
    return {v, v, v};
  }
  const int i = index - 16;
  return {static_cast<std::uint8_t>(kCubeLevels[i / 36]),
          static_cast<std::uint8_t>(kCubeLevels[(i / 6) % 6]),
          static_cast<std::uint8_t>(kCubeLevels[i % 6])};
}

int NearestXterm256(Rgb c) {
  // The cube's nearest point is per channel; the grey ramp wins for
  // near-neutral colours the cube renders too coarsely.
  const int cube = 16 + 36 * NearestLevel(c.r) + 6 * NearestLevel(c.g) + NearestLevel(c.b);
  int best = cube;
  int best_d = Dist(c, Xterm256Rgb(cube));
  const int mean = (c.r + c.g + c.b) / 3;
  int grey = 232 + std::max(0, std::min(23, (mean - 3) / 10));
  for (int g = std::max(232, grey - 1); g <= std::min(255, grey + 1); ++g) {
    const int d = Dist(c, Xterm256Rgb(g));
    if (d < best_d) {
      best_d = d;
      best = g;
    }
  }
  return best;
}

PairCache::Slot PairCache::Get(int fg, int bg) {
  const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(fg)) << 32) |
                            static_cast<std::uint32_t>(bg);
  if (auto it = pairs_.find(key); it != pairs_.end()) return {it->second, false};
  if (static_cast<int>(pairs_.size()) >= capacity_) {
    pairs_.clear();
    ++generation_;
  }
  const int pair = first_ + static_cast<int>(pairs_.size());
  pairs_.emplace(key, pair);
  return {pair, true};
}

}  // namespace bc::app::console
