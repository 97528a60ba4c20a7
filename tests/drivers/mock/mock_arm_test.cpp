#include "drivers/mock/mock_arm.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "drivers/mock/mock_camera.hpp"
#include "drivers/mock/mock_teleop.hpp"

namespace bc::mock {
namespace {

TEST(MockArm, RecordsEveryCommandAndEchoesTheLast) {
  MockArm arm({0.1, 0, 0, 0, 0, 0});
  Joints q{};
  ASSERT_TRUE(arm.Read(q));
  EXPECT_EQ(q, (Joints{0.1, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(arm.Write({0.2, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(arm.Write({0.3, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(arm.Read(q));
  EXPECT_EQ(q[0], 0.3);
  ASSERT_EQ(arm.write_count(), 2);
  EXPECT_EQ(arm.writes()[0][0], 0.2);
  EXPECT_EQ(arm.writes()[1][0], 0.3);
  EXPECT_EQ(arm.read_count(), 2);
}

TEST(MockArm, QueuedReadsComeFirstThenTheResponseFunction) {
  MockArm arm;
  arm.QueueReads({{1, 0, 0, 0, 0, 0}, {2, 0, 0, 0, 0, 0}});
  arm.SetResponse([](const Joints& cmd) {
    Joints out = cmd;
    out[0] += 0.5;  // a servo that lags its command
    return out;
  });
  arm.Write({10, 0, 0, 0, 0, 0});
  Joints q{};
  arm.Read(q);
  EXPECT_EQ(q[0], 1);
  arm.Read(q);
  EXPECT_EQ(q[0], 2);
  arm.Read(q);
  EXPECT_EQ(q[0], 10.5);
}

TEST(MockArm, FailsTheNthReadOnly) {
  MockArm arm;
  arm.FailReadAt(3, "serial timeout");
  Joints q{};
  EXPECT_TRUE(arm.Read(q));
  EXPECT_TRUE(arm.Read(q));
  const Status s = arm.Read(q);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.what(), "serial timeout");
  EXPECT_TRUE(arm.Read(q));
}

TEST(MockArm, FailsTheNthWriteButRecordsIt) {
  MockArm arm;
  arm.FailWriteAt(2);
  EXPECT_TRUE(arm.Write({1, 0, 0, 0, 0, 0}));
  EXPECT_FALSE(arm.Write({2, 0, 0, 0, 0, 0}));
  ASSERT_EQ(arm.write_count(), 2);
  EXPECT_FALSE(arm.write_failed()[0]);
  EXPECT_TRUE(arm.write_failed()[1]);
  Joints q{};
  arm.Read(q);
  EXPECT_EQ(q[0], 1);  // the failed command never reached the servos
}

TEST(MockArm, NaNGarbageIsNotFinite) {
  MockArm arm;
  arm.GarbageReadAt(2, Garbage::kNaN);
  Joints q{};
  arm.Read(q);
  EXPECT_TRUE(std::isfinite(q[0]));
  arm.Read(q);
  for (double v : q) EXPECT_TRUE(std::isnan(v));
}

TEST(MockArm, OutOfRangeGarbageExceedsLimits) {
  MockArm arm;
  arm.GarbageReadAt(1, Garbage::kOutOfRange);
  Joints q{};
  arm.Read(q);
  for (int j = 0; j < kJointCount; ++j) EXPECT_GT(q[j], kAl5dLimits.hi[j]);
}

TEST(MockArm, HangBlocksTheCallerForTheGivenTime) {
  // Measured on a steady clock only to show the call blocked; the bound is
  // a lower one (sleep_for never returns early), so it cannot flake.
  MockArm arm;
  arm.HangReadAt(2, std::chrono::milliseconds(30));
  Joints q{};
  arm.Read(q);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(arm.Read(q));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(30));
}

TEST(MockArm, EmergencyStopIsCountedFromAnotherThread) {
  MockArm arm;
  std::thread t([&] { arm.EmergencyStop(); });
  t.join();
  arm.EmergencyStop();
  EXPECT_EQ(arm.estop_count(), 2);
}

TEST(MockCamera, NumbersFramesAndFailsTheNthGrab) {
  MockCamera cam;
  cam.FailGrabAt(3);
  Frame f;
  ASSERT_TRUE(cam.Grab(f));
  EXPECT_EQ(f, MockCamera::FrameFor(1));
  ASSERT_TRUE(cam.Grab(f));
  EXPECT_EQ(f.rgb[0], 2);
  EXPECT_FALSE(cam.Grab(f));
  EXPECT_EQ(cam.grab_count(), 3);
}

TEST(MockTeleop, PlaysTheScriptThenPressesStop) {
  TeleopCommand go;
  go.velocity[0] = 0.5;
  MockTeleop teleop({go, go});
  teleop.FailPollAt(4);
  TeleopCommand c;
  ASSERT_TRUE(teleop.Poll(c));
  EXPECT_EQ(c, go);
  ASSERT_TRUE(teleop.Poll(c));
  ASSERT_TRUE(teleop.Poll(c));
  EXPECT_TRUE(c.Has(kButtonStop));
  EXPECT_FALSE(teleop.Poll(c));
}

TEST(MockArm, FailsTheNthEmergencyStop) {
  MockArm arm;
  arm.FailEmergencyStopAt(2, StatusCode::kTimeout, "no reply to STOP");
  EXPECT_TRUE(arm.EmergencyStop());
  const Status s = arm.EmergencyStop();
  EXPECT_EQ(s.code(), StatusCode::kTimeout);
  EXPECT_EQ(s.what(), "no reply to STOP");
  EXPECT_TRUE(arm.EmergencyStop());
  EXPECT_EQ(arm.estop_count(), 3);
}

}  // namespace
}  // namespace bc::mock
