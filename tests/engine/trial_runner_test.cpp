#include "engine/trial_runner.hpp"

#include <gtest/gtest.h>
#include <sched.h>

#include <chrono>
#include <limits>
#include <thread>

#include "engine/arm_component.hpp"
#include "tests/engine/fakes.hpp"

namespace bc {
namespace {

using testing::FakeArm;
using testing::FakeCamera;
using testing::MemoryTrialSink;
using testing::StallingCamera;

// Turns the base toward 0.4 rad, then closes the gripper once.
class ScriptedPolicy : public ControlPolicy {
 public:
  int resets = 0;
  int nan_at = -1;
  int t = 0;
  Status Reset(const Frame&) override {
    ++resets;
    return {};
  }
  Status Act(const Frame&, const Joints& cur, Joints& target) override {
    target = cur;
    target[0] = cur[0] < 0.4 ? cur[0] + 0.05 : 0.4;
    if (t == nan_at) target[0] = std::numeric_limits<double>::quiet_NaN();
    if (t > 20) target[kGripper] = 1.1;
    ++t;
    return {};
  }
};

GroundTruth TruthFor(const FakeArm& arm) {
  const double err = (0.4 - arm.joints[0]) * 100.0;
  return {32.0 + err, 32.0, err < 5 ? 1.0 : 0.5, std::nullopt};
}

TEST(RunTrial, HundredStepsStoredAndScoredAsSuccess) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  GroundTruthJudge judge([&] { return TruthFor(arm); });
  VirtualClock clock;
  MemoryTrialSink sink;
  int last_closures = 0;
  TrialOptions opt;
  opt.on_step = [&](const TrialStep&, const Frame&, int c) { last_closures = c; };
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink, opt);
  ASSERT_TRUE(r.status.ok()) << r.status.what();
  EXPECT_EQ(sink.steps.size(), 100u);
  EXPECT_EQ(sink.steps.back().t_ms, 9900);
  EXPECT_EQ(policy.resets, 1);
  EXPECT_EQ(r.info.outcome, TrialOutcome::kSuccess) << ToString(r.info.reason);
  EXPECT_EQ(r.info.closures.size(), 1u);
  EXPECT_EQ(last_closures, 1);
  EXPECT_EQ(r.info.scorer, "auto");
  EXPECT_EQ(sink.finished.outcome, TrialOutcome::kSuccess);
  // The gripper's command is clamped to its max step per tick.
  EXPECT_DOUBLE_EQ(sink.steps[21].command[kGripper], kAl5dLimits.max_step[kGripper]);
}

TEST(RunTrial, NonFinitePolicyOutputIsAFaultThatStopsTheArm) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  policy.nan_at = 7;
  GroundTruthJudge judge([&] { return TruthFor(arm); });
  VirtualClock clock;
  MemoryTrialSink sink;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink);
  EXPECT_FALSE(r.status.ok());
  EXPECT_EQ(r.info.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(r.info.reason, FailureReason::kFault);
  EXPECT_EQ(sink.steps.size(), 7u);
  EXPECT_EQ(arm.estops, 1);
  EXPECT_EQ(arm.written.size(), 7u);  // nothing sent for the faulty step
  EXPECT_EQ(sink.finishes, 1);
}

TEST(RunTrial, WriteFaultKeepsStepsAndMarksFault) {
  FakeArm arm;
  arm.fail_write_at = 12;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  GroundTruthJudge judge([&] { return TruthFor(arm); });
  VirtualClock clock;
  MemoryTrialSink sink;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink);
  EXPECT_EQ(r.info.reason, FailureReason::kFault);
  EXPECT_EQ(sink.steps.size(), 12u);
  EXPECT_NE(r.info.fault.find("write failed"), std::string::npos);
}

TEST(RunTrial, OperatorAbortIsAborted) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  std::atomic<bool> abort{false};
  GroundTruthJudge judge([&] {
    if (arm.written.size() == 30) abort = true;
    return TruthFor(arm);
  });
  VirtualClock clock;
  MemoryTrialSink sink;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink, {}, &abort);
  EXPECT_EQ(r.info.outcome, TrialOutcome::kAborted);
  EXPECT_EQ(r.info.reason, FailureReason::kAborted);
  EXPECT_FALSE(IsScored(r.info.outcome));
  EXPECT_EQ(sink.finished.outcome, TrialOutcome::kAborted);
  EXPECT_EQ(arm.estops, 1);
}

// The console's Space sets the e-stop flag with the abort: its own outcome.
TEST(RunTrial, EmergencyStopFlagIsEstoppedNotAborted) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  std::atomic<bool> abort{false}, estop{false};
  GroundTruthJudge judge([&] {
    if (arm.written.size() == 12) estop = abort = true;
    return TruthFor(arm);
  });
  VirtualClock clock;
  MemoryTrialSink sink;
  TrialOptions options;
  options.estop = &estop;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink, options, &abort);
  EXPECT_EQ(r.info.outcome, TrialOutcome::kEstopped);
  EXPECT_EQ(r.info.reason, FailureReason::kEstop);
  EXPECT_TRUE(r.status.ok());
  EXPECT_EQ(arm.estops, 1);
}

// An arm whose stop latched refuses the next command with kEstop; that is
// the stop ending the trial, not a fault of the policy or the driver.
TEST(RunTrial, CommandRefusedByALatchedArmIsEstoppedNotAFault) {
  FakeArm driver;
  ArmComponent arm(driver);
  ASSERT_TRUE(arm.Configure().ok());
  ASSERT_TRUE(arm.Activate().ok());
  FakeCamera camera(driver);
  ScriptedPolicy policy;
  GroundTruthJudge judge([&] {
    if (driver.written.size() == 7) {
      EXPECT_TRUE(arm.Latch().ok());
    }
    return TruthFor(driver);
  });
  VirtualClock clock;
  MemoryTrialSink sink;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink);
  EXPECT_EQ(r.info.outcome, TrialOutcome::kEstopped);
  EXPECT_EQ(r.info.reason, FailureReason::kEstop);
  EXPECT_EQ(driver.written.size(), 7u);  // nothing reached the arm after the latch
  EXPECT_TRUE(r.status.ok()) << r.status.what();
  EXPECT_EQ(r.info.fault, "");
}

// The outcome stays what ended the trial; the failed stop is reported.
TEST(RunTrial, FailedEmergencyStopAfterAnAbortIsReported) {
  FakeArm arm;
  arm.fail_estop = true;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  std::atomic<bool> abort{false};
  GroundTruthJudge judge([&] {
    if (arm.written.size() == 5) abort = true;
    return TruthFor(arm);
  });
  VirtualClock clock;
  MemoryTrialSink sink;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink, {}, &abort);
  EXPECT_EQ(arm.estops, 1);
  EXPECT_EQ(r.info.reason, FailureReason::kAborted);
  ASSERT_FALSE(r.status.ok());
  EXPECT_EQ(r.status.code(), StatusCode::kEstop);
  EXPECT_EQ(r.status.what(), "emergency stop failed: fake arm: stop failed");
  EXPECT_EQ(sink.finished.fault, r.status.what());
}

TEST(RunTrial, FailedEmergencyStopAfterAFaultKeepsTheFirstFault) {
  FakeArm arm;
  arm.fail_write_at = 7;
  arm.fail_estop = true;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  GroundTruthJudge judge([&] { return TruthFor(arm); });
  VirtualClock clock;
  MemoryTrialSink sink;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink);
  EXPECT_EQ(r.info.reason, FailureReason::kFault);
  EXPECT_EQ(r.status.code(), StatusCode::kFault);
  EXPECT_EQ(r.status.what(),
            "fake arm: write failed; emergency stop failed: fake arm: stop failed");
  EXPECT_EQ(sink.finished.fault, r.status.what());
}

TEST(RunTrial, OperatorJudgeAsksOnlyWhenOneClosure) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  int asked = 0;
  OperatorJudge judge([&] {
    ++asked;
    return true;
  });
  VirtualClock clock;
  MemoryTrialSink sink;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink);
  EXPECT_EQ(asked, 1);
  EXPECT_EQ(r.info.outcome, TrialOutcome::kSuccess);
  EXPECT_EQ(r.info.scorer, "operator");
  EXPECT_FALSE(sink.steps.front().truth.has_value());
}

/// A virtual clock whose every other tick comes late.
class LateEveryOtherTick final : public Clock {
 public:
  std::int64_t NowMs() const override { return inner_.NowMs(); }
  bool WaitNextTick() override {
    inner_.WaitNextTick();
    const bool on_time = ++n_ % 2 == 1;
    if (!on_time) ++late_;
    return on_time;
  }
  void Restart() override {
    inner_.Restart();
    n_ = 0;
    late_ = 0;
  }
  bool IsVirtual() const override { return true; }
  int LateTicks() const override { return late_; }

 private:
  VirtualClock inner_;
  int n_ = 0;
  int late_ = 0;
};

TEST(RunTrial, LateTicksAreCounted) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedPolicy policy;
  GroundTruthJudge judge([&] { return TruthFor(arm); });
  LateEveryOtherTick clock;
  MemoryTrialSink sink;
  TrialOptions opt;
  opt.steps = 10;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink, opt);
  EXPECT_EQ(r.late_ticks, 5);
  EXPECT_EQ(r.loop_scheduling, "");  // a virtual clock: the thread is left alone
  // The trial carries them, as its sink stores them.
  EXPECT_EQ(sink.finished.late_ticks, 5);
  EXPECT_EQ(sink.finished.clock, "virtual");
  EXPECT_FALSE(sink.finished.worst_period_ms);
}

TEST(RunTrial, WallClockTrialStoresItsLateTicksAndWorstPeriod) {
  FakeArm arm;
  FakeCamera fake(arm);
  // One step hangs for six 10 ms periods: every tick slot it missed is late.
  StallingCamera camera(fake, 3, std::chrono::milliseconds(60));
  ScriptedPolicy policy;
  GroundTruthJudge judge([&] { return TruthFor(arm); });
  WallClock clock(std::chrono::milliseconds(10));
  MemoryTrialSink sink;
  TrialOptions opt;
  opt.steps = 8;
  opt.realtime = false;
  const TrialResult r = RunTrial(arm, camera, policy, judge, clock, {}, sink, opt);
  EXPECT_GE(r.late_ticks, 5);  // counted once per missed slot, not once per stall
  EXPECT_EQ(sink.finished.clock, "wall");
  ASSERT_TRUE(sink.finished.late_ticks);
  EXPECT_EQ(*sink.finished.late_ticks, r.late_ticks);
  ASSERT_TRUE(sink.finished.worst_period_ms);
  EXPECT_GE(*sink.finished.worst_period_ms, 60.0);
}

TEST(RunTrial, WallClockLoopRunsRealtimeWherePermittedAndRestoresTheThread) {
  int before = -1, during = -1, after = -1;
  std::string note;
  std::thread([&] {
    FakeArm arm;
    FakeCamera camera(arm);
    ScriptedPolicy policy;
    GroundTruthJudge judge([&] { return TruthFor(arm); });
    WallClock clock(std::chrono::milliseconds(5));
    MemoryTrialSink sink;
    TrialOptions opt;
    opt.steps = 3;
    opt.on_step = [&](const TrialStep&, const Frame&, int) { during = ::sched_getscheduler(0); };
    before = ::sched_getscheduler(0);
    note = RunTrial(arm, camera, policy, judge, clock, {}, sink, opt).loop_scheduling;
    after = ::sched_getscheduler(0);
  }).join();
  if (note.rfind("SCHED_FIFO", 0) == 0) {
    EXPECT_EQ(during, SCHED_FIFO);
  } else {
    EXPECT_NE(note.find("(SCHED_FIFO refused: "), std::string::npos) << note;
    EXPECT_EQ(during, before);
  }
  EXPECT_EQ(after, before);
}

}  // namespace
}  // namespace bc
