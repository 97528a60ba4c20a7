// The engine's per-layer counters (profile.hpp) and the split conv halves
// the network uses (im2col from bytes, col2im with the ReLU mask).
#include "engine/nn/profile.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "engine/nn/adam.hpp"
#include "engine/nn/batch_trainer.hpp"
#include "engine/nn/conv2d.hpp"
#include "engine/nn/network.hpp"
#include "engine/nn/policy.hpp"
#include "engine/nn/synthetic.hpp"
#include "tests/engine/nn/gradient_check.hpp"

namespace bc::nn {
namespace {

using testing::RandomVector;

HyperParams Small() { return testing::SmallHyper(); }

std::int64_t Calls(const LayerProfile& p, Layer l, Pass pass) {
  return p[l].calls[static_cast<int>(pass)];
}

TEST(NnProfile, TrainerCountsEveryLayerCallPerChunk) {
  std::vector<DemoData> demos;
  for (int i = 0; i < 2; ++i) demos.push_back(MakeSyntheticDemo(i, i ? 0.8 : -0.8, 12, i));
  const std::vector<const DemoData*> ptrs = {&demos[0], &demos[1]};
  const HyperParams hp = Small();
  const NetShape shape = NetShape::From(hp);
  const Normalisation norm = FitNormalisation(ptrs, ActionRep::kDelta);
  for (int threads : {1, 2}) {
    BatchTrainer trainer(shape, hp.history, ActionRep::kDelta, norm, ptrs,
                         ChunkCapacity{4, 4 + hp.history - 1, 2}, threads);
    std::vector<Chunk> chunks(2);
    for (int c = 0; c < 2; ++c) {
      std::vector<WindowRef> refs;
      for (int t = 0; t < 4; ++t) refs.push_back({c, t + 2});
      BuildChunk(ptrs, refs, hp.history, chunks[c]);
    }
    std::vector<float> params = InitParams(shape, 1), grads(params.size());
    trainer.Gradient(params, chunks, grads);  // not enabled: nothing counted
    trainer.EnableProfile(true);
    for (int i = 0; i < kLayerCount; ++i) {
      EXPECT_EQ(trainer.Profile().layer[i].calls[0] + trainer.Profile().layer[i].calls[1], 0);
    }
    const std::vector<float> before = grads;
    trainer.Gradient(params, chunks, grads);
    EXPECT_EQ(grads, before);  // counting changes nothing
    const LayerProfile p = trainer.Profile();
    // conv1 makes its columns inside its own time, block by block.
    EXPECT_EQ(Calls(p, Layer::kIm2col, Pass::kForward), 2 * 3);
    EXPECT_EQ(Calls(p, Layer::kCol2im, Pass::kBackward), 2 * 3);  // conv1 has no input gradient
    for (Layer l : {Layer::kConv1, Layer::kConv2, Layer::kConv3, Layer::kConv4, Layer::kEncoder,
                    Layer::kLstmProject, Layer::kLstm, Layer::kHead}) {
      EXPECT_EQ(Calls(p, l, Pass::kForward), 2) << LayerName(l);
      EXPECT_EQ(Calls(p, l, Pass::kBackward), 2) << LayerName(l);
      EXPECT_GE(p[l].ns[0], 0);
    }
    EXPECT_EQ(Calls(p, Layer::kLoss, Pass::kForward), 2);
    EXPECT_EQ(Calls(p, Layer::kGradReduce, Pass::kForward), trainer.threads());
    EXPECT_EQ(Calls(p, Layer::kAdam, Pass::kForward), 0);

    LayerProfile adam_profile;
    Adam adam(params.size(), 1e-3);
    adam.SetProfile(&adam_profile);
    adam.Step(params, grads, &trainer.pool());
    adam.Step(params, grads);
    EXPECT_EQ(Calls(adam_profile, Layer::kAdam, Pass::kForward), 2);

    trainer.ClearProfile();
    EXPECT_EQ(Calls(trainer.Profile(), Layer::kConv1, Pass::kForward), 0);
    trainer.EnableProfile(false);
    trainer.Gradient(params, chunks, grads);
    EXPECT_EQ(Calls(trainer.Profile(), Layer::kConv1, Pass::kForward), 0);
  }
}

TEST(NnProfile, PolicyCountsEncodeAndRecurrencePerStep) {
  const DemoData demo = MakeSyntheticDemo(0, 0.5, 8, 3);
  ModelRecord m;
  m.hyper = Small();
  m.weights = InitParams(NetShape::From(m.hyper), 2);
  std::vector<const DemoData*> ptrs = {&demo};
  m.norm = FitNormalisation(ptrs, ActionRep::kDelta);
  Policy policy(m);
  policy.EnableProfile(true);
  policy.Reset(demo.frames[0]);
  Joints next{};
  for (int t = 0; t < 5; ++t) ASSERT_TRUE(policy.Step(demo.frames[t], demo.joints[t], next).ok());
  const LayerProfile& p = policy.profile();
  EXPECT_EQ(Calls(p, Layer::kIm2col, Pass::kForward), 3 * 6);  // conv1's are inside it
  EXPECT_EQ(Calls(p, Layer::kConv1, Pass::kForward), 6);
  EXPECT_EQ(Calls(p, Layer::kEncoder, Pass::kForward), 6);
  EXPECT_EQ(Calls(p, Layer::kLstmProject, Pass::kForward), 6);
  EXPECT_EQ(Calls(p, Layer::kLstm, Pass::kForward), 5);
  EXPECT_EQ(Calls(p, Layer::kHead, Pass::kForward), 5);
  for (int i = 0; i < kLayerCount; ++i) EXPECT_EQ(p.layer[i].calls[1], 0) << i;
  policy.EnableProfile(false);
  ASSERT_TRUE(policy.Step(demo.frames[5], demo.joints[5], next).ok());
  EXPECT_EQ(Calls(policy.profile(), Layer::kLstm, Pass::kForward), 0);
}

// The halves give exactly what the whole layer gives, bytes included, and a
// smaller batch after a larger one (the padding taps are never rewritten).
TEST(NnConv2dHalves, MatchTheWholeLayerBitForBit) {
  const ConvShape shape{3, 4, 5, 2, 2, 8};
  const int frames = 3, os = shape.OutSide();
  const std::size_t frame_size = std::size_t(shape.in_c) * shape.in_side * shape.in_side;
  std::vector<std::vector<std::uint8_t>> bytes(frames, std::vector<std::uint8_t>(frame_size));
  std::vector<float> x(frame_size * frames);
  for (int f = 0; f < frames; ++f)
    for (std::size_t k = 0; k < frame_size; ++k) {
      bytes[f][k] = static_cast<std::uint8_t>((f * 97 + k * 31) % 256);
      x[f * frame_size + k] = float(bytes[f][k]) / float(255);
    }
  const std::vector<const std::uint8_t*> ptrs = {bytes[0].data(), bytes[1].data(), bytes[2].data()};
  const std::vector<double> pd = RandomVector(shape.ParamCount(), 4);
  const std::vector<float> params(pd.begin(), pd.end());
  const std::size_t out_size = std::size_t(shape.out_c) * os * os * frames;

  Conv2d<float> whole(shape), halves(shape);
  whole.Reserve(frames, true);
  halves.Reserve(frames, true);
  std::vector<float> a(out_size), b(out_size);
  whole.Forward(params.data(), x.data(), frames, a.data());
  halves.Im2colBytes(ptrs.data(), frames);
  halves.FromCols(params.data(), frames, b.data(), true);
  for (std::size_t k = 0; k < out_size; ++k) ASSERT_EQ(b[k], std::max(a[k], 0.f)) << k;

  // One frame after three: the same as a fresh layer on that frame.
  Conv2d<float> fresh(shape);
  fresh.Reserve(1, false);
  std::vector<float> one(out_size / frames), again(out_size / frames);
  fresh.Forward(params.data(), x.data() + frame_size, 1, one.data());
  whole.Forward(params.data(), x.data() + frame_size, 1, again.data());
  EXPECT_EQ(one, again);

  // Backward: Col2im with a mask == Backward, then the mask.
  whole.Forward(params.data(), x.data(), frames, a.data());
  halves.Im2col(x.data(), frames);
  halves.FromCols(params.data(), frames, b.data(), false);
  EXPECT_EQ(a, b);
  const std::vector<double> rd = RandomVector(out_size, 5);
  const std::vector<float> r(rd.begin(), rd.end());
  std::vector<float> mask(x.size());
  for (std::size_t k = 0; k < mask.size(); ++k) mask[k] = k % 3 == 0 ? 0.f : x[k];
  std::vector<float> dpa(params.size(), 0.f), dpb(params.size(), 0.f);
  std::vector<float> dxa(x.size(), 7.f), dxb(x.size(), 7.f);
  whole.Backward(params.data(), r.data(), frames, dpa.data(), dxa.data());
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k] <= 0.f) dxa[k] = 0.f;
  halves.BackwardToCols(params.data(), r.data(), frames, dpb.data(), true);
  halves.Col2im(frames, dxb.data(), mask.data());
  EXPECT_EQ(dpa, dpb);
  EXPECT_EQ(dxa, dxb);
}

}  // namespace
}  // namespace bc::nn
