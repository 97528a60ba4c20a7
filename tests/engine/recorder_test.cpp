#include "engine/recorder.hpp"

#include <gtest/gtest.h>

#include <sched.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "tests/engine/fakes.hpp"

namespace bc {
namespace {

using testing::FakeArm;
using testing::FakeCamera;
using testing::StallingCamera;
using testing::MemoryDemoSink;
using testing::ScriptedTeleop;

TeleopCommand TurnThenStop(int tick, int stop_at) {
  TeleopCommand c;
  c.velocity[0] = 0.5;  // rad/s
  if (tick == stop_at) c.buttons = kButtonStop;
  return c;
}

TEST(RecordDemo, StoresFrameJointsCommandPerTickAndCompletesOnStop) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) { return TurnThenStop(t, 9); });
  VirtualClock clock;
  MemoryDemoSink sink;
  DemoInfo info;
  info.placement = "left";
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, info, sink);

  ASSERT_TRUE(r.status.ok()) << r.status.what();
  EXPECT_EQ(r.info.status, DemoStatus::kComplete);
  ASSERT_EQ(sink.frames.size(), 10u);
  EXPECT_EQ(r.info.frame_count, 10);
  EXPECT_DOUBLE_EQ(r.info.achieved_hz, 10.0);
  EXPECT_EQ(r.info.late_ticks, 0);
  for (int t = 0; t < 10; ++t) {
    const FrameRecord& f = sink.frames[t];
    EXPECT_EQ(f.index, t);
    EXPECT_EQ(f.t_ms, 100 * t);
    EXPECT_EQ(f.frame.rgb[0], t);               // the t-th grab
    EXPECT_NEAR(f.joints[0], 0.05 * t, 1e-12);  // a[t] read before the command
    EXPECT_DOUBLE_EQ(f.command.velocity[0], 0.5);
  }
  EXPECT_NEAR(arm.joints[0], 0.5, 1e-12);  // a[10] = a[9] + 0.5 rad/s * 0.1 s
  EXPECT_EQ(sink.finishes, 1);
  EXPECT_EQ(sink.finished.status, DemoStatus::kComplete);
  EXPECT_EQ(arm.estops, 0);
}

TEST(RecordDemo, CommandsAreSafetyClamped) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) {
    TeleopCommand c;
    c.velocity[1] = 100.0;  // absurd: 10 rad per tick
    if (t == 30) c.buttons = kButtonStop;
    return c;
  });
  VirtualClock clock;
  MemoryDemoSink sink;
  RecordDemo(arm, camera, teleop, clock, {}, sink);
  ASSERT_FALSE(arm.written.empty());
  EXPECT_DOUBLE_EQ(arm.written[0][1], kAl5dLimits.max_step[1]);
  EXPECT_DOUBLE_EQ(arm.written.back()[1], kAl5dLimits.hi[1]);
}

TEST(RecordDemo, ReadFaultCutsShortKeepsFramesAndStopsArm) {
  FakeArm arm;
  arm.fail_read_at = 5;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) { return TurnThenStop(t, 50); });
  VirtualClock clock;
  MemoryDemoSink sink;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink);
  EXPECT_FALSE(r.status.ok());
  EXPECT_EQ(r.info.status, DemoStatus::kCutShort);
  EXPECT_EQ(sink.frames.size(), 5u);
  EXPECT_EQ(r.info.frame_count, 5);
  EXPECT_NE(r.info.fault.find("read failed"), std::string::npos);
  EXPECT_EQ(arm.estops, 1);
  EXPECT_EQ(sink.finished.status, DemoStatus::kCutShort);
}

TEST(RecordDemo, StoreFaultCutsShortAndStopsArm) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) { return TurnThenStop(t, 50); });
  VirtualClock clock;
  MemoryDemoSink sink;
  sink.fail_append_at = 3;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink);
  EXPECT_EQ(r.info.status, DemoStatus::kCutShort);
  EXPECT_EQ(sink.frames.size(), 3u);
  EXPECT_NE(r.info.fault.find("disk full"), std::string::npos);
  EXPECT_EQ(arm.estops, 1);
}

TEST(RecordDemo, DiscardButtonMarksDiscarded) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) {
    TeleopCommand c;
    if (t == 4) c.buttons = kButtonDiscard;
    return c;
  });
  VirtualClock clock;
  MemoryDemoSink sink;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink);
  EXPECT_EQ(r.info.status, DemoStatus::kDiscarded);
  EXPECT_EQ(sink.frames.size(), 4u);
  EXPECT_TRUE(r.info.fault.empty());
}

TEST(RecordDemo, InterruptFlagCutsShort) {
  FakeArm arm;
  FakeCamera camera(arm);
  std::atomic<bool> stop{false};
  ScriptedTeleop teleop([&](int t) {
    if (t == 6) stop = true;
    return TeleopCommand{};
  });
  VirtualClock clock;
  MemoryDemoSink sink;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink, {}, &stop);
  EXPECT_EQ(r.info.status, DemoStatus::kCutShort);
  EXPECT_EQ(sink.frames.size(), 7u);
  EXPECT_NE(r.info.fault.find("interrupted"), std::string::npos);
}

TEST(RecordDemo, TickLimitCutsShort) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int) { return TeleopCommand{}; });
  VirtualClock clock;
  MemoryDemoSink sink;
  RecordOptions opt;
  opt.max_ticks = 12;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink, opt);
  EXPECT_EQ(r.info.status, DemoStatus::kCutShort);
  EXPECT_EQ(sink.frames.size(), 12u);
}

// A failed EmergencyStop is always reported, even when nothing else went
// wrong (the operator's e-stop button or a discard ends the demo).
TEST(RecordDemo, FailedEmergencyStopAfterTheEstopButtonIsReported) {
  FakeArm arm;
  arm.fail_estop = true;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) {
    TeleopCommand c;
    if (t == 3) c.buttons = kButtonEStop;
    return c;
  });
  VirtualClock clock;
  MemoryDemoSink sink;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink);
  EXPECT_EQ(arm.estops, 1);
  EXPECT_EQ(r.info.status, DemoStatus::kCutShort);
  EXPECT_EQ(r.status.code(), StatusCode::kEstop);
  EXPECT_EQ(r.status.what(), "emergency stop; emergency stop failed: fake arm: stop failed");
  EXPECT_EQ(sink.finished.fault, r.status.what());
}

TEST(RecordDemo, FailedEmergencyStopAfterADiscardIsReported) {
  FakeArm arm;
  arm.fail_estop = true;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) {
    TeleopCommand c;
    if (t == 2) c.buttons = kButtonDiscard;
    return c;
  });
  VirtualClock clock;
  MemoryDemoSink sink;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink);
  EXPECT_EQ(r.info.status, DemoStatus::kDiscarded);
  ASSERT_FALSE(r.status.ok());
  EXPECT_EQ(r.status.code(), StatusCode::kEstop);
  EXPECT_EQ(r.status.what(), "emergency stop failed: fake arm: stop failed");
  EXPECT_EQ(sink.finished.fault, r.status.what());
}

TEST(RecordDemo, FailedEmergencyStopAfterAFaultKeepsTheFirstFault) {
  FakeArm arm;
  arm.fail_read_at = 4;
  arm.fail_estop = true;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int) { return TeleopCommand{}; });
  VirtualClock clock;
  MemoryDemoSink sink;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink);
  EXPECT_EQ(r.status.code(), StatusCode::kFault);  // the read's, not the stop's
  EXPECT_EQ(r.status.what(), "fake arm: read failed; emergency stop failed: fake arm: stop failed");
  EXPECT_EQ(sink.finished.fault, r.status.what());
}

TEST(RecordDemo, FaultsCarryTheirCode) {
  FakeArm arm;
  FakeCamera camera(arm);
  std::atomic<bool> stop{true};
  ScriptedTeleop teleop([](int) { return TeleopCommand{}; });
  VirtualClock clock;
  MemoryDemoSink sink;
  EXPECT_EQ(RecordDemo(arm, camera, teleop, clock, {}, sink, {}, &stop).status.code(),
            StatusCode::kInterrupted);
  RecordOptions opt;
  opt.max_ticks = 3;
  EXPECT_EQ(RecordDemo(arm, camera, teleop, clock, {}, sink, opt).status.code(),
            StatusCode::kTimeout);
}

// The loop's scheduling, as on_tick sees it, on a thread of its own so the
// test runner's thread is never changed.
struct LoopSeen {
  int before = -1, during = -1, after = -1;
  std::string note;
};

LoopSeen RecordOn(Clock& clock, bool realtime) {
  LoopSeen seen;
  std::thread([&] {
    FakeArm arm;
    FakeCamera camera(arm);
    ScriptedTeleop teleop([](int t) { return TurnThenStop(t, 2); });
    MemoryDemoSink sink;
    RecordOptions options;
    options.realtime = realtime;
    options.on_tick = [&](const FrameRecord&) { seen.during = ::sched_getscheduler(0); };
    seen.before = ::sched_getscheduler(0);
    seen.note = RecordDemo(arm, camera, teleop, clock, {}, sink, options).loop_scheduling;
    seen.after = ::sched_getscheduler(0);
  }).join();
  return seen;
}

TEST(Recorder, WallClockLoopRunsRealtimeWherePermittedAndRestoresTheThread) {
  WallClock clock(std::chrono::milliseconds(5));
  const LoopSeen seen = RecordOn(clock, true);
  if (seen.note.rfind("SCHED_FIFO", 0) == 0) {
    EXPECT_EQ(seen.note, "SCHED_FIFO priority 10");
    EXPECT_EQ(seen.during, SCHED_FIFO);
  } else {  // no CAP_SYS_NICE here: the loop keeps its scheduling and says why
    EXPECT_NE(seen.note.find("(SCHED_FIFO refused: "), std::string::npos) << seen.note;
    EXPECT_EQ(seen.during, seen.before);
  }
  EXPECT_EQ(seen.after, seen.before);
}

TEST(Recorder, VirtualClockOrRealtimeOffLeavesTheThreadAlone) {
  VirtualClock virtual_clock;
  const LoopSeen v = RecordOn(virtual_clock, true);
  EXPECT_EQ(v.note, "");
  EXPECT_EQ(v.during, v.before);
  WallClock wall(std::chrono::milliseconds(5));
  const LoopSeen w = RecordOn(wall, false);
  EXPECT_EQ(w.note, "");
  EXPECT_EQ(w.during, w.before);
}

TEST(RecordDemo, WallClockDemoCarriesEveryMissedTickAndTheWorstPeriod) {
  FakeArm arm;
  FakeCamera fake(arm);
  // One grab hangs for six 10 ms periods: each slot it missed is a late tick.
  StallingCamera camera(fake, 3, std::chrono::milliseconds(60));
  ScriptedTeleop teleop([](int t) { return TurnThenStop(t, 7); });
  WallClock clock(std::chrono::milliseconds(10));
  MemoryDemoSink sink;
  RecordOptions options;
  options.realtime = false;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink, options);
  ASSERT_TRUE(r.status.ok()) << r.status.what();
  EXPECT_GE(r.info.late_ticks, 5);  // not once for the whole stall
  ASSERT_TRUE(r.info.worst_period_ms);
  EXPECT_GE(*r.info.worst_period_ms, 60.0);
  EXPECT_EQ(sink.finished.late_ticks, r.info.late_ticks);  // what the store is given
  EXPECT_EQ(sink.finished.worst_period_ms, r.info.worst_period_ms);
}

TEST(RecordDemo, VirtualClockDemoHasNoWorstPeriod) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int t) { return TurnThenStop(t, 4); });
  VirtualClock clock;
  MemoryDemoSink sink;
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink);
  EXPECT_EQ(r.info.late_ticks, 0);
  EXPECT_FALSE(r.info.worst_period_ms);
  EXPECT_FALSE(sink.finished.worst_period_ms);
}

TEST(Recorder, LoopPriorityGuardRestoresOnDestruction) {
  std::thread([] {
    const int before = ::sched_getscheduler(0);
    {
      const LoopPriority p(true);
      EXPECT_EQ(::sched_getscheduler(0), p.realtime() ? SCHED_FIFO : before);
    }
    EXPECT_EQ(::sched_getscheduler(0), before);
  }).join();
}

}  // namespace
}  // namespace bc
