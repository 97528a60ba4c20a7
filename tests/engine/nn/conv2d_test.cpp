#include "engine/nn/conv2d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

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

// The first layer's path from bytes, block by block, computes what one
// im2col matrix for the whole batch does: the same output, the same dW and db
// (summed in another order). Five 64x64 frames of conv1 span five blocks.
TEST(NnConv2d, BlocksFromBytesMatchOneIm2colOverTheBatch) {
  const ConvShape shape{3, 16, 5, 2, 2, 64};
  const int frames = 5, os = shape.OutSide();
  std::vector<std::vector<std::uint8_t>> images(frames);
  std::vector<const std::uint8_t*> ptrs;
  for (int f = 0; f < frames; ++f) {
    const std::vector<double> r = RandomVector(std::size_t(shape.in_c) * 64 * 64, 10 + f);
    for (double v : r) images[f].push_back(static_cast<std::uint8_t>((v + 1.0) * 127.5));
    ptrs.push_back(images[f].data());
  }
  std::vector<float> params;
  for (double v : RandomVector(shape.ParamCount(), 4)) params.push_back(static_cast<float>(v));
  std::vector<float> dout;
  for (double v : RandomVector(std::size_t(shape.out_c) * os * os * frames, 5))
    dout.push_back(static_cast<float>(v));

  Conv2d<float> whole(shape), blocks(shape);
  whole.Reserve(frames, false);
  blocks.ReserveBytes(frames);
  std::vector<float> out_whole(dout.size()), out_blocks(dout.size());
  whole.Im2colBytes(ptrs.data(), frames);
  whole.FromCols(params.data(), frames, out_whole.data(), true);
  blocks.ForwardBytes(params.data(), ptrs.data(), frames, out_blocks.data(), true);
  for (std::size_t i = 0; i < out_whole.size(); ++i) ASSERT_NEAR(out_blocks[i], out_whole[i], 1e-5) << i;

  std::vector<float> dw_whole(params.size(), 0.0f), dw_blocks(params.size(), 0.0f);
  whole.BackwardToCols(params.data(), dout.data(), frames, dw_whole.data(), false);
  blocks.BackwardBytes(dout.data(), frames, dw_blocks.data());
  for (std::size_t i = 0; i < dw_whole.size(); ++i) {
    ASSERT_NEAR(dw_blocks[i], dw_whole[i], 1e-4 * (1.0 + std::abs(dw_whole[i]))) << i;
  }
}

}  // namespace
}  // namespace bc::nn
