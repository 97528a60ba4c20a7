#include "engine/nn/network.hpp"

#include <gtest/gtest.h>

#include <cstdint>

#include "tests/engine/nn/gradient_check.hpp"

namespace bc::nn {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomVector;

NetShape TinyShape() {
  NetShape s;
  s.side = 16;
  s.c1 = 2;
  s.c2 = 3;
  s.c3 = 3;
  s.c4 = 4;
  s.feature = 5;
  s.hidden = 4;
  return s;
}

// The whole stack over H = 3 steps: two windows sharing pool frames, so the
// gradient gathered back per distinct frame is checked too.
TEST(NnNetwork, StackGradientMatchesCentralDifferences) {
  const NetShape shape = TinyShape();
  const int frames = 4, windows = 2, steps = 3;
  Network<double> net(shape, Capacity{frames, frames, windows, steps, true});
  std::vector<std::vector<std::uint8_t>> images(frames);
  std::vector<const std::uint8_t*> ptrs;
  unsigned s = 99;
  for (auto& img : images) {
    img.resize(std::size_t(3) * shape.side * shape.side);
    for (auto& b : img) b = static_cast<std::uint8_t>((s = s * 1664525u + 1013904223u) >> 24);
    ptrs.push_back(img.data());
  }
  const std::vector<float> init = InitParams(shape, 3);
  std::vector<double> params(init.begin(), init.end());
  const int idx[steps * windows] = {0, 0, 1, 2, 2, 3};  // window 0 padded with frame 0
  const std::vector<double> r = RandomVector(std::size_t(shape.joints) * windows, 11);
  auto loss = [&] {
    net.Encode(params.data(), ptrs.data(), frames);
    net.Forward(params.data(), idx, windows, steps);
    double l = 0;
    for (std::size_t i = 0; i < r.size(); ++i) l += r[i] * net.Output()[i];
    return l;
  };
  loss();
  std::vector<double> grads(params.size(), 0.0);
  net.Backward(params.data(), r.data(), grads.data());
  ExpectGradientMatches("network dparams", params, grads, loss);
}

TEST(NnNetwork, TorchLayoutRoundTripsAndNamesMatchStateDict) {
  const NetShape shape;  // the full cnn4-lstm
  const std::vector<float> p = InitParams(shape, 1);
  EXPECT_EQ(p.size(), 325350u);  // torch_ref.py's parameter count
  EXPECT_EQ(TorchToEngine(shape, EngineToTorch(shape, p)), p);
  const auto tensors = TorchTensors(shape);
  ASSERT_EQ(tensors.size(), 16u);
  EXPECT_EQ(tensors[0].name, "encoder.0.weight");
  EXPECT_EQ(tensors[8].name, "encoder.9.weight");
  EXPECT_EQ(tensors[8].shape, (std::vector<std::int64_t>{128, 1024}));
  EXPECT_EQ(tensors[12].name, "lstm.bias_ih_l0");
  EXPECT_EQ(tensors[15].name, "head.bias");
  EXPECT_EQ(tensors[15].offset + tensors[15].count, 325350);
}

}  // namespace
}  // namespace bc::nn
