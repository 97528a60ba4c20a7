#pragma once
// The pose that centres the plant in a simulated world, for tests and the
// contact-sheet program: base and wrist searched on a grid, then refined.
#include <cmath>
#include <cstdint>

#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/trial_rules.hpp"

namespace bc::sim::testing {

inline Joints CentringPose(const SimWorld& w) {
  Joints best = w.StartPose();
  double best_err = 1e9;
  for (double step : {0.02, 0.002}) {
    const Joints around = best;
    for (double db = -40 * step; db <= 40 * step; db += step) {
      for (double dw = -40 * step; dw <= 40 * step; dw += step) {
        Joints q = around;
        q[0] += db;
        q[3] += dw;
        const GroundTruth g = w.TruthAt(q);
        const double err = std::hypot(g.centre_x - kImageCentrePx, g.centre_y - kImageCentrePx);
        if (err < best_err) {
          best_err = err;
          best = q;
        }
      }
    }
  }
  return best;
}

/// The frame of episode (`offset`, `seed`) under `opt` with the arm at rest
/// on the centring pose.
inline Frame CentredFrame(const SimOptions& opt, double offset, std::uint64_t seed) {
  VirtualClock clock;
  SimWorld w(offset, seed, clock, opt);
  w.arm().Write(CentringPose(w));
  clock.Advance(3000);
  Frame f;
  w.camera().Grab(f);
  return f;
}

}  // namespace bc::sim::testing
