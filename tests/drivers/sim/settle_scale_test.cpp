// What the success rule's settle threshold means in the image: how far the
// plant's projected centre moves when one joint moves by the threshold in a
// tick, at the pose that centres it (docs/simulator.md quotes these).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/drivers/sim/centring.hpp"

namespace bc::sim {
namespace {

TEST(SettleScale, TheThresholdMovesTheCentredPlantByAPixelOrTwoATick) {
  const SuccessRule rule;
  for (double offset : {-1.0, 1.0}) {
    VirtualClock clock;
    const SimWorld w(offset, 1, clock);
    const Joints q = testing::CentringPose(w);
    const GroundTruth at = w.TruthAt(q);
    double largest = 0.0;
    for (int j = 0; j < kGripper; ++j) {
      Joints moved = q;
      moved[j] += rule.settle_step_rad;
      const GroundTruth g = w.TruthAt(moved);
      const double px = std::hypot(g.centre_x - at.centre_x, g.centre_y - at.centre_y);
      std::printf("offset %+.0f: %s +%.3f rad moves the plant %.2f px\n", offset,
                  kJointNames[j].data(), rule.settle_step_rad, px);
      largest = std::max(largest, px);
    }
    // A still arm by the rule blurs the plant by at most a pixel or two a
    // tick: what a person watching the arm would call stabilised.
    EXPECT_GT(largest, 0.2) << offset;
    EXPECT_LT(largest, 2.5) << offset;
  }
}

}  // namespace
}  // namespace bc::sim
