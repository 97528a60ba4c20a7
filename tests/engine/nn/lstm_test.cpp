#include "engine/nn/lstm.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/engine/nn/gradient_check.hpp"

namespace bc::nn {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomVector;

// Two windows of H = 3 over a pool of 4 columns that they share (as windows
// of one demo do); L = sum(R .* h_H).
TEST(NnLstm, BpttGradientMatchesCentralDifferences) {
  const LstmShape shape{3, 4};
  Lstm<double> lstm(shape);
  const int windows = 2, steps = 3, pool_n = 4;
  lstm.Reserve(windows, steps);
  const int idx[steps * windows] = {0, 1, 1, 2, 2, 3};  // t-major
  std::vector<double> params = RandomVector(shape.ParamCount(), 7);
  std::vector<double> x = RandomVector(std::size_t(shape.in) * pool_n, 8);
  const std::vector<double> r = RandomVector(std::size_t(shape.hidden) * windows, 9);
  std::vector<double> pool(std::size_t(shape.Gates()) * pool_n);
  auto loss = [&] {
    lstm.Project(params.data(), x.data(), pool_n, pool.data());
    lstm.Forward(params.data(), pool.data(), idx, windows, steps);
    double l = 0;
    for (std::size_t i = 0; i < r.size(); ++i) l += r[i] * lstm.LastHidden()[i];
    return l;
  };
  loss();
  std::vector<double> dparams(params.size(), 0.0), dpool(pool.size(), 0.0), dx(x.size());
  lstm.Backward(params.data(), r.data(), dparams.data(), dpool.data());
  lstm.ProjectBackward(params.data(), x.data(), dpool.data(), pool_n, dparams.data(), dx.data());
  ExpectGradientMatches("lstm dparams", params, dparams, loss);
  ExpectGradientMatches("lstm dx", x, dx, loss);
}

// One step from zero state: h = o * tanh(i * g), PyTorch's gate order i, f, g, o.
TEST(NnLstm, GateOrderIsIfgo) {
  const LstmShape shape{1, 1};
  Lstm<double> lstm(shape);
  lstm.Reserve(1, 1);
  // W_ih = [1, 2, 3, 4]^T (i, f, g, o), W_hh = 0, b_ih = 0, b_hh = [0.1, 0, 0, 0].
  const std::vector<double> params{1, 2, 3, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0.1, 0, 0, 0};
  const double x = 0.5;
  std::vector<double> pool(4);
  lstm.Project(params.data(), &x, 1, pool.data());
  const int idx = 0;
  lstm.Forward(params.data(), pool.data(), &idx, 1, 1);
  auto sig = [](double a) { return 1 / (1 + std::exp(-a)); };
  const double expect = sig(4 * x) * std::tanh(sig(1 * x + 0.1) * std::tanh(3 * x));
  EXPECT_NEAR(lstm.LastHidden()[0], expect, 1e-15);
}

}  // namespace
}  // namespace bc::nn
