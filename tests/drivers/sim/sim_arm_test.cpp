#include "drivers/sim/sim_arm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace bc::sim {
namespace {

// The board's side: what Read returns, as the SSC-32U's pulse query does.
TEST(SimArm, BoardRampsEachCommandOverOneTick) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  ASSERT_TRUE(arm.Write({0.1, -0.05, 0, 0, 0, 0}));
  clock.Advance(50);
  Joints q{};
  ASSERT_TRUE(arm.Read(q));
  EXPECT_NEAR(q[0], 0.05, 1e-12);  // halfway through the group move
  EXPECT_NEAR(q[1], -0.025, 1e-12);
  clock.Advance(50);
  ASSERT_TRUE(arm.Read(q));
  EXPECT_NEAR(q[0], 0.1, 1e-12);  // every joint arrives together, at the tick
  EXPECT_NEAR(q[1], -0.05, 1e-12);
}

TEST(SimArm, HornsLagAMovingCommandThenOvershootAndSettleInTheDeadband) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  const ServoModel& s = arm.servo();
  double target = 0.0, peak = 0.0;
  for (int tick = 0; tick < 5; ++tick) {  // five ticks at 0.8 rad/s
    target += 0.08;
    arm.Write({target, 0, 0, 0, 0, 0});
    clock.Advance(100);
    EXPECT_LT(arm.Current()[0], arm.Pulses()[0]) << "tick " << tick;  // lagging
  }
  for (int ms = 0; ms < 1000; ++ms) {  // hold: the horn runs past, then comes back
    peak = std::max(peak, arm.Current()[0]);
    clock.Advance(1);
  }
  EXPECT_GT(peak, target + 1e-3);  // past the command...
  EXPECT_LT(peak, target + 0.05);  // ...by a wobble, not a swing
  EXPECT_LE(std::abs(arm.Current()[0] - target), s.deadband_rad / 2.0 + 1e-12);
  EXPECT_EQ(arm.Speeds()[0], 0.0);  // at rest
}

TEST(SimArm, HornSeesACommandOnePwmFrameLate) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  arm.Write({0.2, 0, 0, 0, 0, 0});
  clock.Advance(arm.servo().frame_ms);
  EXPECT_EQ(arm.Current()[0], 0.0);
  clock.Advance(10);
  EXPECT_GT(arm.Current()[0], 0.0);
}

TEST(SimArm, ANudgeSmallerThanHalfTheDeadbandDoesNotMoveTheHorn) {
  VirtualClock clock;
  SimArm arm(clock, {0.3, 0, 0, 0, 0, 0});
  arm.Write({0.3 + arm.servo().deadband_rad * 0.4, 0, 0, 0, 0, 0});
  clock.Advance(500);
  EXPECT_EQ(arm.Current()[0], 0.3);
  EXPECT_NEAR(arm.Pulses()[0], 0.3 + arm.servo().deadband_rad * 0.4, 1e-12);
}

TEST(SimArm, HornSpeedIsBoundedByTheServoRate) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  arm.Write({1.0, 0, 0, 0, 0, 0});  // far more than a tick's move
  double fastest = 0.0;
  for (int ms = 0; ms < 600; ++ms) {
    clock.Advance(1);
    fastest = std::max(fastest, std::abs(arm.Speeds()[0]));
  }
  EXPECT_LE(fastest, kServoRateRadPerS + 1e-12);
  EXPECT_GT(fastest, 0.9 * kServoRateRadPerS);
  EXPECT_NEAR(arm.Current()[0], 1.0, arm.servo().deadband_rad);
}

TEST(SimArm, IdealHornsArePulses) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0}, kAl5dLimits, ServoModel::Ideal());
  arm.Write({0.1, 0, 0, 0, 0, 0});
  clock.Advance(30);
  EXPECT_EQ(arm.Current(), arm.Pulses());
  EXPECT_NEAR(arm.Speeds()[0], 1.0, 1e-12);
  clock.Advance(70);
  EXPECT_NEAR(arm.Current()[0], 0.1, 1e-12);
  EXPECT_EQ(arm.Speeds()[0], 0.0);
}

TEST(SimArm, RestOffsetStaysWithinHalfTheDeadband) {
  VirtualClock clock;
  const double half = ServoModel{}.deadband_rad / 2.0;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0}, kAl5dLimits, ServoModel{},
             {0.5 * half, -3.0 * half, 0, 0, 0, 0});
  clock.Advance(1000);
  EXPECT_DOUBLE_EQ(arm.Current()[0], 0.5 * half);
  EXPECT_DOUBLE_EQ(arm.Current()[1], -half);
  EXPECT_EQ(arm.Pulses(), Joints{});
}

TEST(SimArm, ClampsToLimitsAndIgnoresNonFinite) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0.3});
  arm.Write({9, -9, 0, 0, 0, std::numeric_limits<double>::quiet_NaN()});
  clock.Advance(5000);
  const Joints q = arm.Current();
  EXPECT_NEAR(q[0], kAl5dLimits.hi[0], ServoModel{}.deadband_rad / 2.0);
  EXPECT_LE(q[0], kAl5dLimits.hi[0]);  // the end stop
  EXPECT_NEAR(q[1], kAl5dLimits.lo[1], ServoModel{}.deadband_rad / 2.0);
  EXPECT_DOUBLE_EQ(q[5], 0.3);
  EXPECT_DOUBLE_EQ(arm.Target()[0], kAl5dLimits.hi[0]);
}

TEST(SimArm, EmergencyStopHoldsThePulsesWhereTheyAre) {
  VirtualClock clock;
  SimArm arm(clock, {0, 0, 0, 0, 0, 0});
  arm.Write({1.0, 0, 0, 0, 0, 0});
  clock.Advance(50);
  ASSERT_TRUE(arm.EmergencyStop());
  const double held = arm.Pulses()[0];
  EXPECT_NEAR(held, 0.5, 1e-12);
  clock.Advance(1000);
  EXPECT_DOUBLE_EQ(arm.Pulses()[0], held);
  EXPECT_NEAR(arm.Current()[0], held, arm.servo().deadband_rad / 2.0 + 1e-12);
}

}  // namespace
}  // namespace bc::sim
