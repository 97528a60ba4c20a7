#pragma once
// Central-difference gradient check in double precision (tiny-dnn style):
// every analytic derivative must match (L(x + eps) - L(x - eps)) / (2 eps)
// within |analytic - numeric| <= kAbsTol + kRelTol * |numeric|.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "engine/records.hpp"

namespace bc::nn::testing {

inline constexpr double kGradEps = 1e-6;
inline constexpr double kAbsTol = 1e-7;
inline constexpr double kRelTol = 1e-5;

/// Perturbs each of x's entries in turn, calling loss() (which reads x).
inline void ExpectGradientMatches(const std::string& what, std::vector<double>& x,
                                  const std::vector<double>& analytic,
                                  const std::function<double()>& loss) {
  ASSERT_EQ(x.size(), analytic.size()) << what;
  double worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double keep = x[i];
    x[i] = keep + kGradEps;
    const double up = loss();
    x[i] = keep - kGradEps;
    const double down = loss();
    x[i] = keep;
    const double numeric = (up - down) / (2 * kGradEps);
    const double err = std::abs(analytic[i] - numeric);
    worst = std::max(worst, err / (kAbsTol + kRelTol * std::abs(numeric)));
    EXPECT_LE(err, kAbsTol + kRelTol * std::abs(numeric))
        << what << "[" << i << "] analytic " << analytic[i] << " numeric " << numeric;
  }
  EXPECT_LE(worst, 1.0) << what;
}

inline std::vector<double> RandomVector(std::size_t n, unsigned seed, double lo = -1,
                                        double hi = 1) {
  std::vector<double> v(n);
  unsigned s = seed * 2654435761u + 12345u;
  for (double& x : v) {
    s = s * 1664525u + 1013904223u;
    x = lo + (hi - lo) * (s >> 8) / double(1u << 24);
  }
  return v;
}

/// A reduced network (history 3, width 4-8, batch 8) that keeps a test to
/// about a second.
inline HyperParams SmallHyper() {
  HyperParams h;
  h.history = 3;
  h.conv1 = h.conv2 = h.conv3 = h.conv4 = 4;
  h.feature = 8;
  h.hidden = 8;
  h.batch = 8;
  return h;
}

}  // namespace bc::nn::testing
