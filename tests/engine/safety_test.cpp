#include "engine/safety.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace bc {
namespace {

TEST(SafetyClamp, LimitsChangePerTick) {
  const Joints cur{0, 0, 0, 0, 0, 0};
  const Joints target{1.0, -1.0, 0.05, 0, 0, 1.0};
  const Joints out = SafetyClamp(target, cur, kAl5dLimits);
  EXPECT_DOUBLE_EQ(out[0], kAl5dLimits.max_step[0]);
  EXPECT_DOUBLE_EQ(out[1], -kAl5dLimits.max_step[1]);
  EXPECT_DOUBLE_EQ(out[2], 0.05);
  EXPECT_DOUBLE_EQ(out[5], kAl5dLimits.max_step[5]);
}

TEST(SafetyClamp, ClampsToJointLimits) {
  Joints cur = kAl5dLimits.hi;
  Joints target = cur;
  for (double& v : target) v += 0.1;
  const Joints out = SafetyClamp(target, cur, kAl5dLimits);
  for (int j = 0; j < kJointCount; ++j) EXPECT_DOUBLE_EQ(out[j], kAl5dLimits.hi[j]);
}

TEST(SafetyClamp, NonFiniteTargetHoldsJoint) {
  const Joints cur{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  Joints target = cur;
  target[2] = std::numeric_limits<double>::quiet_NaN();
  target[3] = std::numeric_limits<double>::infinity();
  const Joints out = SafetyClamp(target, cur, kAl5dLimits);
  EXPECT_DOUBLE_EQ(out[2], 0.3);
  EXPECT_DOUBLE_EQ(out[3], 0.4);
  EXPECT_FALSE(AllFinite(target));
  EXPECT_TRUE(AllFinite(out));
}

}  // namespace
}  // namespace bc
