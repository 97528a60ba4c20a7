// The arm lifecycle and the e-stop latch: only an active, unlatched arm takes a
// command; the latch refuses every command after it and Release moves nothing.
#include "engine/arm_component.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "tests/engine/fakes.hpp"

namespace bc {
namespace {

using testing::FakeArm;

TEST(ArmComponent, OnlyAnActiveArmTakesCommands) {
  FakeArm fake;
  ArmComponent arm(fake);
  Joints q{};
  EXPECT_EQ(arm.Read(q).code(), StatusCode::kInactive);  // unconfigured
  ASSERT_TRUE(arm.Configure());
  EXPECT_EQ(arm.state(), ArmState::kInactive);
  EXPECT_TRUE(arm.Read(q));
  EXPECT_EQ(arm.Write({0.1, 0, 0, 0, 0, 0}).code(), StatusCode::kInactive);
  EXPECT_TRUE(fake.written.empty());
  ASSERT_TRUE(arm.Activate());
  EXPECT_TRUE(arm.Write({0.1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(fake.written.size(), 1u);
  ASSERT_TRUE(arm.Deactivate());
  EXPECT_EQ(arm.Write({0.2, 0, 0, 0, 0, 0}).code(), StatusCode::kInactive);
  EXPECT_EQ(fake.written.size(), 1u);
}

TEST(ArmComponent, LatchRefusesCommandsAndReleaseMovesNothing) {
  FakeArm fake;
  ArmComponent arm(fake);
  ASSERT_TRUE(arm.Configure());
  ASSERT_TRUE(arm.Activate());
  ASSERT_TRUE(arm.Write({0.2, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(arm.Latch());
  EXPECT_EQ(fake.estops, 1);
  EXPECT_TRUE(arm.latched());
  EXPECT_EQ(arm.state(), ArmState::kInactive);
  EXPECT_EQ(arm.Write({0.3, 0, 0, 0, 0, 0}).code(), StatusCode::kEstop);
  EXPECT_EQ(arm.Activate().code(), StatusCode::kEstop);
  Joints q{};
  EXPECT_TRUE(arm.Read(q));  // reading never moves the arm
  arm.Release();
  EXPECT_FALSE(arm.latched());
  EXPECT_EQ(arm.state(), ArmState::kInactive);  // motion needs a fresh Activate
  EXPECT_EQ(fake.written.size(), 1u);
  EXPECT_EQ(fake.estops, 1);
  EXPECT_EQ(fake.joints[0], 0.2);
  ASSERT_TRUE(arm.Activate());
  EXPECT_TRUE(arm.Write({0.25, 0, 0, 0, 0, 0}));
}

TEST(ArmComponent, TheLoopsStopDoesNotLatch) {
  FakeArm fake;
  ArmComponent arm(fake);
  ASSERT_TRUE(arm.Configure());
  ASSERT_TRUE(arm.Activate());
  ASSERT_TRUE(arm.EmergencyStop());
  EXPECT_FALSE(arm.latched());
  EXPECT_EQ(arm.state(), ArmState::kInactive);
  EXPECT_TRUE(arm.Activate());
}

TEST(ArmComponent, LatchReportsAFailedStopAndStillLatches) {
  FakeArm fake;
  fake.fail_estop = true;
  ArmComponent arm(fake);
  ASSERT_TRUE(arm.Configure());
  ASSERT_TRUE(arm.Activate());
  const Status s = arm.Latch();
  EXPECT_EQ(s.code(), StatusCode::kDisconnected);
  EXPECT_TRUE(arm.latched());
  EXPECT_EQ(arm.state(), ArmState::kFailed);
  EXPECT_EQ(arm.Write({}).code(), StatusCode::kEstop);
}

// A driver that drops off the bus and comes back through OnRecover.
class DroppingArm final : public Arm {
 public:
  bool gone = false;
  int recovers = 0;
  int reads = 0;
  Status Read(Joints& out) override {
    ++reads;
    if (gone) return Status::Fault(StatusCode::kDisconnected, "port vanished");
    out = {};
    return {};
  }
  Status Write(const Joints&) override { return {}; }
  Status EmergencyStop() override { return {}; }
  const JointLimits& Limits() const override { return kAl5dLimits; }
  std::string Describe() const override { return "dropping"; }
  Status OnRecover() override {
    ++recovers;
    gone = false;
    return {};
  }
};

TEST(ArmComponent, ADisconnectFailsItUntilRecover) {
  DroppingArm fake;
  ArmComponent arm(fake);
  ASSERT_TRUE(arm.Configure());
  ASSERT_TRUE(arm.Activate());
  fake.gone = true;
  Joints q{};
  EXPECT_EQ(arm.Read(q).code(), StatusCode::kDisconnected);
  EXPECT_EQ(arm.state(), ArmState::kFailed);
  const Status refused = arm.Read(q);  // not passed on to the driver
  EXPECT_EQ(refused.code(), StatusCode::kDisconnected);
  EXPECT_EQ(refused.what(), "port vanished");
  EXPECT_EQ(fake.reads, 1);
  EXPECT_EQ(arm.Activate().code(), StatusCode::kDisconnected);
  ASSERT_TRUE(arm.Recover());
  EXPECT_EQ(fake.recovers, 1);
  EXPECT_EQ(arm.state(), ArmState::kInactive);
  EXPECT_TRUE(arm.Read(q));
  EXPECT_TRUE(arm.Recover());  // nothing to recover: no driver call
  EXPECT_EQ(fake.recovers, 1);
}

// A slow driver written from one thread and latched from another: once
// Latch() returns, no command reaches the driver.
class SlowArm final : public Arm {
 public:
  std::atomic<int> writes{0};
  std::atomic<bool> stopped{false};
  std::atomic<bool> wrote_after_stop{false};
  Status Read(Joints& out) override {
    out = {};
    return {};
  }
  Status Write(const Joints&) override {
    if (stopped) wrote_after_stop = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ++writes;
    return {};
  }
  Status EmergencyStop() override {
    stopped = true;
    return {};
  }
  const JointLimits& Limits() const override { return kAl5dLimits; }
  std::string Describe() const override { return "slow"; }
};

TEST(ArmComponent, NoCommandReachesTheDriverAfterTheLatch) {
  SlowArm fake;
  ArmComponent arm(fake);
  ASSERT_TRUE(arm.Configure());
  ASSERT_TRUE(arm.Activate());
  std::atomic<int> refused{0};
  std::atomic<bool> quit{false};
  std::thread loop([&] {
    while (!quit) {
      if (arm.Write({}).code() == StatusCode::kEstop) ++refused;
    }
  });
  while (fake.writes < 5) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(arm.Latch());
  const int at_latch = fake.writes.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  quit = true;
  loop.join();
  EXPECT_EQ(fake.writes.load(), at_latch);
  EXPECT_FALSE(fake.wrote_after_stop.load());
  EXPECT_GT(refused.load(), 0);
}

}  // namespace
}  // namespace bc
