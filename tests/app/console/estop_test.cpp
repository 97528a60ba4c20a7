// The console's emergency stop end to end but headless: the rig worker on the
// simulator and on a counting hardware arm, and the console driven by keys.
// Space latches on every screen; nothing queued reaches the arm; nothing that
// moves it starts until R and y release the stop, and releasing moves nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <thread>

#include "app/console/console_app.hpp"
#include "app/console/rig_worker.hpp"
#include "drivers/mock/mock_camera.hpp"
#include "tests/app/console/rig_fixture.hpp"

namespace bc::app::console {
namespace {

/// Stores named "estop-<test>" in the temp folder.
class TempDb : public testing::TempDb {
 public:
  explicit TempDb(const std::string& name) : testing::TempDb("estop-" + name) {}
};

bool WaitUntil(const std::function<bool()>& done, int ms = 10000) {
  return testing::WaitUntil(done, ms);
}

void Sleep(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

/// A rig on the simulator, storing into `db`, seed 3.
RigOptions SimRig(const TempDb& db) {
  RigOptions o;
  o.db_path = db.path();
  o.seed = 3;
  return o;
}

// The tester's `2 r Left Left Left Space`, after the base was moved once: the
// three queued Lefts never reach the arm, which holds exactly where it was.
TEST(RigWorkerStop, QueuedTeleopNeverMovesTheArmAfterTheStop) {
  TempDb db("queued");
  RigWorker rig(SimRig(db));
  ASSERT_TRUE(rig.StartRecording(-1.0, false));
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().ticks >= 1; }));
  rig.keyboard().Nudge(0, +1);  // base +0.5 rad/s for 4 ticks: +0.20 rad
  rig.keyboard().Nudge(0, +1);
  const int t0 = rig.Status().ticks;
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().ticks >= t0 + 8; }));  // moved, at rest
  const Joints before = rig.Status().joints;
  ASSERT_GT(before[0], 0.15);

  rig.keyboard().Nudge(0, +1);
  rig.keyboard().Nudge(0, +1);
  rig.keyboard().Nudge(0, +1);
  rig.EmergencyStop();
  RigStatus s = rig.Status();
  ASSERT_TRUE(s.estopped);
  ASSERT_TRUE(s.held_ok) << s.estop_fault;
  EXPECT_EQ(s.held, before);
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().job == RigJob::kIdle; }));
  Sleep(800);  // longer than the queued motion would have lasted
  s = rig.Status();
  ASSERT_TRUE(s.joints_ok);
  EXPECT_EQ(s.joints, before);  // exactly: the pose shown is the pose held
  EXPECT_EQ(s.held, before);
  ASSERT_TRUE(s.last_demo.has_value());
  EXPECT_EQ(s.last_demo->status, DemoStatus::kCutShort);
  EXPECT_TRUE(s.estopped);
}

// The simulator's preview scene was built on the worker's first tick and
// rebuilt (the old one unhooked first) on a placement change; a stop in
// either gap found no arm and reported "the stop FAILED (no arm connected)".
// A stop at once after start, and stops at every moment of a rebuild's tick
// (0 to 100 ms after the change, 2.5 ms apart), always latch an arm.
TEST(RigWorkerStop, AStopAtStartOrDuringAPreviewRebuildLatchesAnArm) {
  TempDb db("rebuild");
  RigWorker rig(SimRig(db));
  rig.EmergencyStop();
  ASSERT_TRUE(rig.Status().held_ok) << "at start: " << rig.Status().estop_fault;
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(rig.ReleaseStop());
    rig.SetPlacement(i % 2 == 0 ? 1.0 : -1.0);
    std::this_thread::sleep_for(std::chrono::microseconds(2500 * i));
    rig.EmergencyStop();
    const RigStatus s = rig.Status();
    ASSERT_TRUE(s.estopped);
    ASSERT_FALSE(s.stop_failed) << "stop " << i << ": " << s.estop_fault;
    ASSERT_TRUE(s.held_ok) << "stop " << i << ": " << s.estop_fault;
  }
}

TEST(RigWorkerStop, NothingThatMovesStartsAndSubmitNeverClearsTheStop) {
  TempDb db("refuse");
  RigOptions o;
  o.db_path = db.path();
  RigWorker rig(std::move(o));
  rig.EmergencyStop();
  EXPECT_EQ(rig.StartRecording(-1.0, false).code(), StatusCode::kEstop);
  EXPECT_EQ(rig.StartRecording(-1.0, true).code(), StatusCode::kEstop);
  EXPECT_EQ(rig.StartTrial(1, -1.0, false).code(), StatusCode::kEstop);
  EXPECT_EQ(rig.Home().code(), StatusCode::kEstop);
  EXPECT_EQ(rig.StartRecording(-1.0, false).what(), kEstopRefusal);
  Sleep(300);
  const RigStatus s = rig.Status();
  EXPECT_TRUE(s.estopped);
  EXPECT_EQ(s.job, RigJob::kIdle);
  EXPECT_FALSE(s.last_demo.has_value());
  EXPECT_FALSE(s.last_trial.has_value());

  ASSERT_TRUE(rig.ReleaseStop());
  EXPECT_FALSE(rig.Status().estopped);
  ASSERT_TRUE(rig.StartRecording(-1.0, false));  // after the release, it starts
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().job == RigJob::kRecording; }));
  rig.EmergencyStop();
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().job == RigJob::kIdle; }));
  EXPECT_TRUE(rig.Status().estopped);
}

// A hardware arm that counts what reaches it (thread-safe: the test reads the
// counters while the worker drives it).
class CountingArm final : public Arm {
 public:
  std::atomic<int> writes{0}, estops{0};
  std::atomic<bool> stopped{false}, wrote_after_stop{false};
  Status Read(Joints& out) override {
    out = pose_;
    return {};
  }
  Status Write(const Joints& target) override {
    if (stopped) wrote_after_stop = true;
    pose_ = target;
    ++writes;
    return {};
  }
  Status EmergencyStop() override {
    stopped = true;
    ++estops;
    return {};
  }
  const JointLimits& Limits() const override { return kAl5dLimits; }
  std::string Describe() const override { return "counting arm"; }

 private:
  Joints pose_{0.0, -0.25, -0.25, 1.0, 0.0, 0.0};  // driver calls are serialised by the component
};

TEST(RigWorkerStop, NoCommandAfterTheStopAndReleaseMovesNothing) {
  TempDb db("hw");
  auto arm = std::make_unique<CountingArm>();
  CountingArm* raw = arm.get();
  auto hw = std::make_unique<Hardware>();
  hw->arm = std::move(arm);
  hw->camera = std::make_unique<mock::MockCamera>();
  RigOptions o;
  o.db_path = db.path();
  o.hardware = std::move(hw);
  RigWorker rig(std::move(o));
  ASSERT_TRUE(rig.StartRecording(-1.0, false));
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().ticks >= 3; }));
  for (int i = 0; i < 3; ++i) rig.keyboard().Nudge(0, +1);
  rig.EmergencyStop();
  const RigStatus at_stop = rig.Status();
  ASSERT_TRUE(at_stop.held_ok);
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().job == RigJob::kIdle; }));
  Sleep(300);
  EXPECT_FALSE(raw->wrote_after_stop.load());
  const int writes = raw->writes.load(), estops = raw->estops.load();
  EXPECT_EQ(rig.Status().fault, "emergency stop");  // the demo says what ended it

  ASSERT_TRUE(rig.ReleaseStop());
  Sleep(300);
  EXPECT_EQ(raw->writes.load(), writes);  // releasing sends nothing
  EXPECT_EQ(raw->estops.load(), estops);
  EXPECT_FALSE(raw->wrote_after_stop.load());
  const RigStatus after = rig.Status();
  EXPECT_FALSE(after.estopped);
  EXPECT_EQ(after.joints, at_stop.held);
  EXPECT_EQ(after.fault, "");  // and that goes with the stop: no stale "last fault"
}

// ---------------------------------------------------------------- by keys
ConsoleOptions Sim(const TempDb& db) {
  ConsoleOptions o;
  o.db_path = db.path();
  o.seed = 7;
  return o;
}

TEST(ConsoleStop, SpaceThenRecordOrTeleopStartsNothing) {
  TempDb db("keys");
  ConsoleApp app(Sim(db));
  app.HandleKey('2');
  app.HandleKey(' ');
  app.HandleKey('r');
  EXPECT_EQ(app.snapshot().notice, kEstopRefusal);
  app.HandleKey('e');
  EXPECT_EQ(app.snapshot().notice, kEstopRefusal);
  app.HandleKey(kKeyLeft);
  EXPECT_EQ(app.snapshot().notice, kEstopRefusal);
  Sleep(300);
  app.Refresh();
  EXPECT_EQ(app.snapshot().job, RigJob::kIdle);
  EXPECT_EQ(app.snapshot().demo_total, 0);
  EXPECT_TRUE(app.snapshot().estopped);
  EXPECT_EQ(app.Draw().Text().find("ready"), std::string::npos);
}

TEST(ConsoleStop, HomeUnderTheStopIsRefusedWithTheReason) {
  TempDb db("home");
  ConsoleApp app(Sim(db));
  app.HandleKey(' ');
  app.HandleKey('h');
  EXPECT_EQ(app.snapshot().notice, kEstopRefusal);
  EXPECT_NE(app.Draw().Text().find(kEstopRefusal), std::string::npos);
}

TEST(ConsoleStop, ReleaseNeedsRThenYAndMovesNothing) {
  TempDb db("release");
  ConsoleApp app(Sim(db));
  app.HandleKey('2');
  app.HandleKey(' ');
  Sleep(200);
  app.Refresh();
  ASSERT_TRUE(app.snapshot().estopped);
  const Joints before = app.snapshot().joints;

  app.HandleKey('y');  // a y on its own releases nothing
  app.Refresh();
  EXPECT_TRUE(app.snapshot().estopped);
  app.HandleKey('R');
  EXPECT_EQ(app.snapshot().question.kind, Question::Kind::kReleaseStop);
  EXPECT_NE(app.snapshot().question.text.find("y releases"), std::string::npos);
  EXPECT_EQ(app.snapshot().notice, "");  // on the modal line, not also as a notice
  app.HandleKey('n');                    // anything but y keeps the stop
  app.Refresh();
  EXPECT_TRUE(app.snapshot().estopped);
  EXPECT_FALSE(app.snapshot().question.open());
  EXPECT_EQ(app.snapshot().notice, "release cancelled: E-STOP still latched");
  app.HandleKey('R');
  app.HandleKey('r');  // not an answer: keeps the stop and starts nothing
  app.Refresh();
  EXPECT_TRUE(app.snapshot().estopped);
  EXPECT_EQ(app.snapshot().job, RigJob::kIdle);

  app.HandleKey('R');
  app.HandleKey('y');
  app.Refresh();
  EXPECT_FALSE(app.snapshot().estopped);
  Sleep(300);
  app.Refresh();
  EXPECT_EQ(app.snapshot().joints, before);
  EXPECT_EQ(app.snapshot().job, RigJob::kIdle);
  app.HandleKey('r');  // released: recording starts again
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kRecording;
  }));
  app.HandleKey(' ');
}

// Issue 22, 4: the key line and help read the stop's gate, as the dispatch does.
TEST(ConsoleStop, KeysTheStopRefusesAreDimmedAndHelpAndAbortSayTheStop) {
  TempDb db("dimmed");
  ConsoleApp app(Sim(db));
  app.HandleKey('2');
  app.HandleKey(' ');
  app.Refresh();
  ASSERT_TRUE(app.snapshot().estopped);
  bool seen = false;
  for (const Line& l : app.KeyLine(200, 2)) {
    for (const Span& sp : l.spans) {
      if (sp.text == "r:record" || sp.text == "e:expert" || sp.text == "h:home") {
        EXPECT_EQ(sp.style, Style::kDim) << sp.text;
        seen = true;
      }
    }
  }
  EXPECT_TRUE(seen);
  app.HandleKey('?');
  const std::string help = app.Draw().Text();
  const std::size_t record = help.find("record a demo");
  ASSERT_NE(record, std::string::npos) << help;
  EXPECT_NE(help.find(std::string("now: ") + kEstopRefusal, record), std::string::npos) << help;
  app.HandleKey('x');  // closes help
  app.HandleKey('4');
  app.HandleKey('a');
  EXPECT_EQ(app.snapshot().notice, kEstopRefusal);
}

}  // namespace
}  // namespace bc::app::console
