#include "engine/nn/synthetic.hpp"

#include <algorithm>
#include <cmath>

#include "engine/nn/rng.hpp"

namespace bc::nn {

DemoData MakeSyntheticDemo(std::int64_t id, double offset, int frames, std::uint64_t seed) {
  Rng rng(seed);
  DemoData d;
  d.id = id;
  d.offset = offset;
  d.frames.resize(frames);
  d.joints.resize(frames);
  const double goal = 0.8 * offset + rng.Uniform(-0.05, 0.05);  // base angle facing the plant
  Joints a{0.0, 0.2, 0.3, -0.2, 0.0, 0.0};
  const int close_at = frames - std::max(2, frames / 8);
  for (int t = 0; t < frames; ++t) {
    d.joints[t] = a;
    const double ex = 32.0 + 70.0 * (goal - a[0]);  // disc centre, pixels
    const double ey = 34.0 + 20.0 * (a[1] - 0.45);
    const double r = 9.0 + 6.0 * a[1];
    Frame& f = d.frames[t];
    for (int y = 0; y < kFrameSide; ++y) {
      for (int x = 0; x < kFrameSide; ++x) {
        std::uint8_t* p = f.Pixel(y, x);
        const double dist = std::hypot(x - ex, y - ey);
        const int noise = static_cast<int>(rng.Below(9)) - 4;
        if (dist < r) {
          p[0] = static_cast<std::uint8_t>(40 + noise);
          p[1] = static_cast<std::uint8_t>(150 + noise);
          p[2] = static_cast<std::uint8_t>(50 + noise);
        } else {
          p[0] = p[1] = p[2] = static_cast<std::uint8_t>(245 + noise);
        }
      }
    }
    // The expert: proportional turn of the base, slow drift of the arm.
    a[0] += std::clamp(0.25 * (goal - a[0]), -0.12, 0.12) + rng.Uniform(-0.005, 0.005);
    a[1] += 0.02 * (0.6 - a[1]);
    a[2] += 0.015 * (0.1 - a[2]);
    a[3] += rng.Uniform(-0.003, 0.003);
    if (t + 1 >= close_at) a[5] = std::min(1.1, a[5] + 0.3);
  }
  return d;
}

}  // namespace bc::nn
