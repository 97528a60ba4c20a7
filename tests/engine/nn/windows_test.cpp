#include "engine/nn/windows.hpp"

#include <gtest/gtest.h>

namespace bc::nn {
namespace {

DemoData Ramp(int frames) {
  DemoData d;
  d.frames.resize(frames);
  for (int t = 0; t < frames; ++t) {
    d.frames[t].rgb[0] = static_cast<std::uint8_t>(t);
    d.joints.push_back({0.1 * t, 0.0, 0.0, 0.0, 0.0, t * t * 0.01});
  }
  return d;
}

TEST(NnWindows, PaddedAtStartWithFrameZero) {
  EXPECT_EQ(WindowFrame(0, 0, 4), 0);
  EXPECT_EQ(WindowFrame(0, 3, 4), 0);
  EXPECT_EQ(WindowFrame(2, 0, 4), 0);
  EXPECT_EQ(WindowFrame(2, 3, 4), 2);
  EXPECT_EQ(WindowFrame(9, 0, 4), 6);
  EXPECT_EQ(WindowCount(Ramp(10)), 9);
}

TEST(NnWindows, TargetsAndNormalisationWithStdFloor) {
  const DemoData d = Ramp(5);
  EXPECT_NEAR(WindowTarget(d, 2, ActionRep::kDelta)[0], 0.1, 1e-12);
  EXPECT_NEAR(WindowTarget(d, 2, ActionRep::kPosition)[0], 0.3, 1e-12);
  const DemoData* demos[] = {&d};
  const Normalisation n = FitNormalisation(demos, ActionRep::kDelta);
  EXPECT_NEAR(n.mean[0], 0.1, 1e-12);
  EXPECT_EQ(n.std[0], kStdFloor);  // constant delta
  EXPECT_EQ(n.std[1], kStdFloor);  // joint never moves
  EXPECT_GT(n.std[5], kStdFloor);
  const float y[6] = {1, 0, 0, 0, 0, 0};
  const Joints p = ToJointPosition(y, n, ActionRep::kDelta, d.joints[2]);
  EXPECT_NEAR(p[0], 0.2 + 0.1 + kStdFloor, 1e-9);
}

TEST(NnWindows, ChunkEncodesEachSharedFrameOnce) {
  const DemoData a = Ramp(10), b = Ramp(10);
  const DemoData* demos[] = {&a, &b};
  const WindowRef refs[] = {{0, 0}, {0, 1}, {0, 2}, {1, 5}};
  Chunk c;
  BuildChunk(demos, refs, 4, c);
  // Demo 0 windows use frames {0}, {0,1}, {0,1,2}; demo 1's uses 2..5.
  EXPECT_EQ(c.frames.size(), 3u + 4u);
  EXPECT_EQ(c.idx.size(), 16u);
  for (int s = 0; s < 4; ++s) {
    EXPECT_EQ(c.frames[c.idx[s * 4 + 0]], a.frames[0].rgb.data());
    EXPECT_EQ(c.frames[c.idx[s * 4 + 3]], b.frames[2 + s].rgb.data());
  }
  EXPECT_EQ(c.frames[c.idx[3 * 4 + 2]], a.frames[2].rgb.data());
}

}  // namespace
}  // namespace bc::nn
