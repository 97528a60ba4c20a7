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

std::vector<float> Floats(const std::vector<double>& d) { return {d.begin(), d.end()}; }

// |got - want| <= tol * (1 + |want|) everywhere; names the first index that is not.
void ExpectClose(const std::vector<float>& got, const std::vector<float>& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_NEAR(got[i], want[i], tol * (1.0 + std::abs(want[i]))) << i;
  }
}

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

// The first layer's path from bytes (computed directly for conv1's 16
// channels) computes what one im2col matrix for the whole batch does: the
// same output, the same dW and db (summed in another order).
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
  const std::vector<float> params = Floats(RandomVector(shape.ParamCount(), 4));
  const std::vector<float> dout =
      Floats(RandomVector(std::size_t(shape.out_c) * os * os * frames, 5));

  Conv2d<float> whole(shape), blocks(shape);
  whole.Reserve(frames, false);
  blocks.ReserveBytes(frames);
  std::vector<float> out_whole(dout.size()), out_blocks(dout.size());
  whole.Im2colBytes(ptrs.data(), frames);
  whole.FromCols(params.data(), frames, out_whole.data(), true);
  blocks.ForwardBytes(params.data(), ptrs.data(), frames, out_blocks.data(), true);
  ExpectClose(out_blocks, out_whole, 1e-5);

  std::vector<float> dw_whole(params.size(), 0.0f), dw_blocks(params.size(), 0.0f);
  whole.BackwardToCols(params.data(), dout.data(), frames, dw_whole.data(), false);
  blocks.BackwardBytes(dout.data(), frames, dw_blocks.data());
  ExpectClose(dw_blocks, dw_whole, 1e-4);
}

// The direct path (ReserveDirect: out_c and in_c in groups of 16, at least 64
// output pixels a frame) against central differences, with its input
// gradient masked where the mask is not positive, in double.
TEST(NnConv2d, DirectGradientMatchesCentralDifferences) {
  const ConvShape shape{16, 16, 3, 2, 1, 16};
  const int frames = 2, os = shape.OutSide();
  Conv2d<double> conv(shape);
  ASSERT_TRUE(conv.ReserveDirect(frames, true));
  std::vector<double> params = RandomVector(shape.ParamCount(), 1);
  std::vector<double> x =
      RandomVector(std::size_t(shape.in_c) * shape.in_side * shape.in_side * frames, 2);
  const std::vector<double> r = RandomVector(std::size_t(shape.out_c) * os * os * frames, 3);
  std::vector<double> out(r.size());
  auto loss = [&] {
    conv.ForwardDirect(params.data(), x.data(), frames, out.data(), false);
    double l = 0;
    for (std::size_t i = 0; i < out.size(); ++i) l += r[i] * out[i];
    return l;
  };
  loss();
  std::vector<double> dparams(params.size(), 0.0), dx(x.size(), 7.0);
  conv.BackwardDirect(params.data(), r.data(), frames, dparams.data(), dx.data(), nullptr);
  ExpectGradientMatches("direct conv dparams", params, dparams, loss);
  ExpectGradientMatches("direct conv dx", x, dx, loss);

  // The mask zeroes exactly where it is <= 0 and leaves the rest.
  std::vector<double> mask = RandomVector(x.size(), 4), dx_masked(x.size(), 7.0);
  std::vector<double> unused(params.size(), 0.0);
  conv.BackwardDirect(params.data(), r.data(), frames, unused.data(), dx_masked.data(),
                      mask.data());
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(dx_masked[i], mask[i] <= 0 ? 0.0 : dx[i]) << i;
  }
}

// The direct path computes what im2col + GEMM + col2im do, for the station's
// conv2 and conv3 and for shapes that reach its edge cases: stride 1, an odd
// side (column classes of unequal length), rows that are not a multiple of
// the kernels' pixel blocks, and out_c of 48 (three groups).
TEST(NnConv2d, DirectMatchesIm2colAndCol2im) {
  for (const ConvShape shape : {ConvShape{16, 32, 3, 2, 1, 32}, ConvShape{32, 64, 3, 2, 1, 16},
                                ConvShape{16, 32, 3, 1, 1, 12}, ConvShape{32, 48, 3, 2, 1, 17},
                                ConvShape{16, 16, 5, 2, 2, 20}}) {
    SCOPED_TRACE(shape.in_side);
    const int frames = 3, os = shape.OutSide();
    const std::size_t in_size = std::size_t(shape.in_c) * shape.in_side * shape.in_side * frames;
    const std::vector<float> params = Floats(RandomVector(shape.ParamCount(), 6));
    const std::vector<float> x = Floats(RandomVector(in_size, 7));
    const std::vector<float> mask = Floats(RandomVector(in_size, 8));
    const std::vector<float> dz =
        Floats(RandomVector(std::size_t(shape.out_c) * os * os * frames, 9));

    Conv2d<float> gemm(shape), direct(shape);
    gemm.Reserve(frames, true);
    ASSERT_TRUE(direct.ReserveDirect(frames, true));
    std::vector<float> z_gemm(dz.size()), z_direct(dz.size());
    gemm.Im2col(x.data(), frames);
    gemm.FromCols(params.data(), frames, z_gemm.data(), true);
    direct.ForwardDirect(params.data(), x.data(), frames, z_direct.data(), true);
    ExpectClose(z_direct, z_gemm, 1e-4);

    std::vector<float> dw_gemm(params.size(), 0.5f), dw_direct(params.size(), 0.5f);
    std::vector<float> dx_gemm(in_size), dx_direct(in_size, 3.0f);
    gemm.BackwardToCols(params.data(), dz.data(), frames, dw_gemm.data(), true);
    gemm.Col2im(frames, dx_gemm.data(), mask.data());
    direct.BackwardDirect(params.data(), dz.data(), frames, dw_direct.data(), dx_direct.data(),
                          mask.data());
    ExpectClose(dw_direct, dw_gemm, 1e-4);
    ExpectClose(dx_direct, dx_gemm, 1e-4);
  }
}

// conv4's 4x4 output stays on the GEMM path, and so does a layer whose out_c
// is not a multiple of 16; an input gradient needs in_c in groups of 16.
TEST(NnConv2d, DirectPathOnlyWhereItGains) {
  EXPECT_FALSE(Conv2d<float>(ConvShape{64, 64, 3, 2, 1, 8}).ReserveDirect(1, true));
  EXPECT_FALSE(Conv2d<float>(ConvShape{16, 24, 3, 2, 1, 32}).ReserveDirect(1, false));
  EXPECT_FALSE(Conv2d<float>(ConvShape{3, 16, 5, 2, 2, 64}).ReserveDirect(1, true));
  EXPECT_TRUE(Conv2d<float>(ConvShape{3, 16, 5, 2, 2, 64}).ReserveDirect(1, false));
  EXPECT_TRUE(Conv2d<float>(ConvShape{16, 32, 3, 2, 1, 32}).ReserveDirect(1, true));
}

}  // namespace
}  // namespace bc::nn
