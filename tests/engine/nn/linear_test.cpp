#include "engine/nn/linear.hpp"

#include <gtest/gtest.h>

#include "tests/engine/nn/gradient_check.hpp"

namespace bc::nn {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomVector;

TEST(NnLinear, GradientMatchesCentralDifferences) {
  const Linear<double> lin{LinearShape{5, 3}};
  const int n = 4;
  std::vector<double> params = RandomVector(lin.shape.ParamCount(), 4);
  std::vector<double> x = RandomVector(5 * n, 5);
  const std::vector<double> r = RandomVector(3 * n, 6);
  std::vector<double> y(3 * n);
  auto loss = [&] {
    lin.Forward(params.data(), x.data(), n, y.data());
    double l = 0;
    for (std::size_t i = 0; i < y.size(); ++i) l += r[i] * y[i];
    return l;
  };
  std::vector<double> dparams(params.size(), 0.0), dx(x.size());
  lin.Backward(params.data(), x.data(), r.data(), n, dparams.data(), dx.data());
  ExpectGradientMatches("linear dparams", params, dparams, loss);
  ExpectGradientMatches("linear dx", x, dx, loss);
}

TEST(NnLinear, WeightIsRowMajorOutByIn) {
  const Linear<double> lin{LinearShape{2, 1}};
  const std::vector<double> params{3.0, 5.0, 1.0};  // W = [3 5], b = 1
  const std::vector<double> x{1.0, 2.0};
  double y = 0;
  lin.Forward(params.data(), x.data(), 1, &y);
  EXPECT_DOUBLE_EQ(y, 3.0 + 10.0 + 1.0);
}

}  // namespace
}  // namespace bc::nn
