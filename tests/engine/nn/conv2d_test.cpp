#include "engine/nn/conv2d.hpp"

#include <gtest/gtest.h>

#include "tests/engine/nn/gradient_check.hpp"

namespace bc::nn {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomVector;

// L = sum(R .* conv(x)): dL/dZ = R, so Backward(R) must give dL/dW, dL/db, dL/dx.
TEST(NnConv2d, GradientMatchesCentralDifferences) {
  for (const ConvShape shape : {ConvShape{3, 2, 5, 2, 2, 8}, ConvShape{2, 3, 3, 2, 1, 6}}) {
    const int frames = 2, os = shape.OutSide();
    Conv2d<double> conv(shape);
    conv.Reserve(frames, true);
    std::vector<double> params = RandomVector(shape.ParamCount(), 1);
    std::vector<double> x =
        RandomVector(std::size_t(shape.in_c) * shape.in_side * shape.in_side * frames, 2);
    const std::vector<double> r = RandomVector(std::size_t(shape.out_c) * os * os * frames, 3);
    std::vector<double> out(r.size());
    auto loss = [&] {
      conv.Forward(params.data(), x.data(), frames, out.data());
      double l = 0;
      for (std::size_t i = 0; i < out.size(); ++i) l += r[i] * out[i];
      return l;
    };
    loss();
    std::vector<double> dparams(params.size(), 0.0), dx(x.size());
    conv.Backward(params.data(), r.data(), frames, dparams.data(), dx.data());
    ExpectGradientMatches("conv dparams", params, dparams, loss);
    ExpectGradientMatches("conv dx", x, dx, loss);
  }
}

// A hand-computed case pins cross-correlation (not convolution) and padding.
TEST(NnConv2d, IsCrossCorrelationWithZeroPadding) {
  Conv2d<double> conv(ConvShape{1, 1, 3, 2, 1, 4});
  conv.Reserve(1, false);
  std::vector<double> params(10, 0.0);
  params[2] = 1.0;  // W[0, ky=0, kx=2]: reads the pixel up-right of the centre
  params[9] = 0.5;  // bias
  std::vector<double> x(16);
  for (int i = 0; i < 16; ++i) x[i] = i;  // x[y * 4 + x]
  std::vector<double> out(4);
  conv.Forward(params.data(), x.data(), 1, out.data());
  // Output (oy, ox) centred at input (2 oy, 2 ox) reads (2 oy - 1, 2 ox + 1).
  EXPECT_DOUBLE_EQ(out[0], 0.5);  // row -1 is padding
  EXPECT_DOUBLE_EQ(out[1], 0.5);
  EXPECT_DOUBLE_EQ(out[2], 0.5 + 1 * 4 + 1);  // (oy=1, ox=0) reads (1, 1)
  EXPECT_DOUBLE_EQ(out[3], 0.5 + 1 * 4 + 3);  // (1, 1) reads (1, 3)
}

}  // namespace
}  // namespace bc::nn
