#include "engine/nn/adam.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/nn/worker_pool.hpp"
#include "tests/engine/nn/gradient_check.hpp"

namespace bc::nn {
namespace {

using testing::RandomVector;

// The update written out element by element, in float, in the order the
// header states: what the vectorised Step must reproduce bit for bit.
struct ScalarAdam {
  std::vector<float> m, v;
  long t = 0;
  void Step(std::vector<float>& p, const std::vector<float>& g, double lr) {
    ++t;
    const float b1 = 0.9f, b2 = 0.999f;
    const float step = static_cast<float>(lr / (1.0 - std::pow(0.9, double(t))));
    const float inv = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(0.999, double(t))));
    // One rounding per operation: each product is its own statement, so no
    // compiler fuses a multiply into an add (clang does within a statement).
    for (std::size_t i = 0; i < p.size(); ++i) {
      const float m1 = b1 * m[i], m2 = (1.f - b1) * g[i];
      m[i] = m1 + m2;
      const float g2 = (1.f - b2) * g[i];
      const float v1 = b2 * v[i], v2 = g2 * g[i];
      v[i] = v1 + v2;
      const float num = step * m[i];
      const float den = std::sqrt(v[i]) * inv;
      p[i] -= num / (den + 1e-8f);
    }
  }
};

// Any size (here not a multiple of a vector or of the pool's 16-float
// ranges) and any pool give the scalar formula's bits, step after step.
TEST(NnAdam, VectorisedStepIsTheScalarFormulaBitForBit) {
  const std::size_t n = 1003;
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(threads);
    std::vector<float> p0;
    for (double x : RandomVector(n, 11)) p0.push_back(static_cast<float>(x));
    std::vector<float> p = p0, q = p0;
    Adam adam(n, 1e-3);
    ScalarAdam ref{std::vector<float>(n, 0.f), std::vector<float>(n, 0.f)};
    WorkerPool pool(threads);
    for (int s = 0; s < 5; ++s) {
      std::vector<float> g;
      for (double x : RandomVector(n, 20 + s)) g.push_back(static_cast<float>(x * (s + 1)));
      adam.Step(p, g, threads == 1 ? nullptr : &pool);
      ref.Step(q, g, 1e-3);
    }
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(p[i], q[i]) << i;
    EXPECT_EQ(adam.steps(), 5);
  }
}

// The first step moves every parameter by lr against its gradient's sign
// (m / sqrt(v) = g / |g| after bias correction), as torch.optim.Adam does.
TEST(NnAdam, FirstStepIsLrAgainstTheGradientsSign) {
  std::vector<float> p = {0.f, 1.f, -2.f, 3.f};
  const std::vector<float> g = {0.5f, -4.f, 1e-3f, -1e-2f};
  Adam adam(p.size(), 0.01);
  adam.Step(p, g);
  const std::vector<float> want = {-0.01f, 1.01f, -2.01f, 3.01f};
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], want[i], 1e-5) << i;
}

}  // namespace
}  // namespace bc::nn
