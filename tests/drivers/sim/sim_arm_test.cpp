#include "drivers/sim/sim_arm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace bc::sim {
namespace {

TEST(SimArm, SlewsTowardTargetAtServoRate) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  ASSERT_TRUE(arm.Write({1.0, -0.3, 0, 0, 0, 0}));
  clock.Advance(100);
  Joints q{};
  ASSERT_TRUE(arm.Read(q));
  EXPECT_NEAR(q[0], kServoRateRadPerS * 0.1, 1e-12);  // 0.524 rad in 100 ms
  EXPECT_NEAR(q[1], -0.3, 1e-12);                     // short moves finish within a tick
  EXPECT_NEAR(arm.Speeds()[0], kServoRateRadPerS, 1e-12);
  EXPECT_EQ(arm.Speeds()[1], 0.0);
  clock.Advance(200);
  ASSERT_TRUE(arm.Read(q));
  EXPECT_NEAR(q[0], 1.0, 1e-12);
}

TEST(SimArm, SixtyDegreesTakeTwoHundredMilliseconds) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  const double sixty = 60.0 * std::numbers::pi / 180.0;
  arm.Write({sixty, 0, 0, 0, 0, 0});
  clock.Advance(199);
  EXPECT_LT(arm.Current()[0], sixty);
  clock.Advance(1);
  EXPECT_NEAR(arm.Current()[0], sixty, 1e-12);
}

TEST(SimArm, RetargetingMidMoveStartsFromCurrentPosition) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  arm.Write({1.0, 0, 0, 0, 0, 0});
  clock.Advance(50);
  const double mid = arm.Current()[0];
  arm.Write({-1.0, 0, 0, 0, 0, 0});
  clock.Advance(50);
  EXPECT_NEAR(arm.Current()[0], mid - kServoRateRadPerS * 0.05, 1e-12);
}

TEST(SimArm, ClampsToLimitsAndIgnoresNonFinite) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0.3});
  arm.Write({9, -9, 0, 0, 0, std::numeric_limits<double>::quiet_NaN()});
  clock.Advance(5000);
  const Joints q = arm.Current();
  EXPECT_DOUBLE_EQ(q[0], kAl5dLimits.hi[0]);
  EXPECT_DOUBLE_EQ(q[1], kAl5dLimits.lo[1]);
  EXPECT_DOUBLE_EQ(q[5], 0.3);
}

TEST(SimArm, EmergencyStopHoldsPresentPose) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  arm.Write({1.0, 0, 0, 0, 0, 0});
  clock.Advance(100);
  ASSERT_TRUE(arm.EmergencyStop());
  const double held = arm.Current()[0];
  clock.Advance(1000);
  EXPECT_DOUBLE_EQ(arm.Current()[0], held);
}

}  // namespace
}  // namespace bc::sim
