// The rig worker's trial series (N trials per Enter) and the gamepad's e-stop
// button, headless on the simulator: each trial of a series is a fresh scene
// with its own seed; a rerun rebuilds a stored scene from its seed; the
// gamepad's e-stop latches the console exactly as Space does, idle, while
// recording and during a trial, and a stop ends the whole series.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <set>
#include <thread>

#include "app/console/console_app.hpp"
#include "app/console/rig_worker.hpp"
#include "app/services/training.hpp"
#include "tests/app/console/rig_fixture.hpp"

namespace bc::app::console {
namespace {

/// Stores named "series-<test>" in the temp folder.
class TempDb : public testing::TempDb {
 public:
  explicit TempDb(const std::string& name) : testing::TempDb("series-" + name) {}
};

bool WaitUntil(const std::function<bool()>& done, int ms = 20000) {
  return testing::WaitUntil(done, ms);
}

/// A gamepad whose e-stop button the test holds down; sticks at rest.
class FakeGamepad final : public Teleop {
 public:
  explicit FakeGamepad(std::atomic<bool>& estop, std::atomic<int>& polls)
      : estop_(estop), polls_(polls) {}
  Status Poll(TeleopCommand& out) override {
    out = {};
    if (estop_) out.buttons |= kButtonEStop;
    ++polls_;
    return {};
  }
  std::string Describe() const override { return "fake gamepad"; }

 private:
  std::atomic<bool>& estop_;
  std::atomic<int>& polls_;
};

/// Three expert demos and one quick model in `db`; the model's id.
std::int64_t StoreModel(const std::string& db) {
  {
    RigOptions options;
    options.db_path = db;
    options.seed = 3;
    RigWorker rig(std::move(options));
    rig.SetBench(sim::Bench::Randomised());  // the trials below follow the demos' bench
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(WaitUntil([&] { return rig.StartRecording(i == 1 ? 1.0 : -1.0, true).ok(); }));
      EXPECT_TRUE(WaitUntil([&] {
        const RigStatus s = rig.Status();
        return s.last_demo && s.last_demo->id == i + 1 && s.job == RigJob::kIdle;
      }));
    }
  }
  db::Store store(db);
  TrainRequest q;
  q.demos = 1;
  q.epochs = 1;
  q.min_steps = 20;
  return TrainAndStore(store, q).id;
}

TEST(TrialSeries, RunsNTrialsEachAFreshSceneWithItsOwnSeed) {
  TempDb db("n");
  const std::int64_t model = StoreModel(db.path());
  RigOptions options;
  options.db_path = db.path();
  options.seed = 11;
  RigWorker rig(std::move(options));
  ASSERT_TRUE(rig.StartTrial(model, -1.0, false, 3).ok());
  ASSERT_TRUE(WaitUntil([&] {
    const RigStatus s = rig.Status();
    return s.job == RigJob::kIdle && s.series_run == 3;
  }));
  const RigStatus s = rig.Status();
  EXPECT_EQ(s.series_total, 3);
  EXPECT_EQ(s.series.trials, 3);  // none aborted: all scored
  EXPECT_EQ(s.series.aborted + s.series.estopped, 0);
  db::Store store(db.path());
  const std::vector<TrialInfo> trials = store.ListTrials();
  ASSERT_EQ(trials.size(), 3u);
  std::set<std::uint64_t> seeds;
  for (const TrialInfo& t : trials) {
    EXPECT_EQ(t.step_count, 100);
    EXPECT_EQ(t.placement, "left");
    EXPECT_EQ(t.bench, "randomised");  // the bench of the model's demos, stored
    seeds.insert(t.seed);
  }
  EXPECT_EQ(seeds.size(), 3u);

  // A rerun of a stored scene: one trial, from that trial's seed.
  ASSERT_TRUE(rig.StartTrial(model, trials[1].offset, false, 1, trials[1].seed).ok());
  ASSERT_TRUE(WaitUntil([&] {
    const RigStatus r = rig.Status();
    return r.job == RigJob::kIdle && r.last_trial && r.last_trial->id == 4;
  }));
  EXPECT_EQ(rig.Status().last_trial->seed, trials[1].seed);
  EXPECT_EQ(rig.Status().series_total, 1);
}

// Sim demos store the Collect bench: bench:1 unless another is set, and the
// scene they ran on is that bench.
TEST(TrialSeries, ExpertDemosStoreTheCollectBench) {
  TempDb db("bench");
  RigOptions options;
  options.db_path = db.path();
  RigWorker rig(std::move(options));
  for (int i = 0; i < 2; ++i) {
    if (i == 1) rig.SetBench(sim::Bench::FromSeed(2));
    EXPECT_TRUE(WaitUntil([&] { return rig.StartRecording(-1.0, true).ok(); }));
    EXPECT_TRUE(WaitUntil([&] {
      const RigStatus s = rig.Status();
      return s.last_demo && s.last_demo->id == i + 1 && s.job == RigJob::kIdle;
    }));
  }
  db::Store store(db.path());
  const std::vector<DemoInfo> demos = store.ListDemos();
  ASSERT_EQ(demos.size(), 2u);
  EXPECT_EQ(demos[0].bench, "bench:1");
  EXPECT_EQ(demos[1].bench, "bench:2");
  for (const DemoInfo& d : demos) {
    EXPECT_NE(d.config.find("\"" + d.bench + "\""), std::string::npos) << d.config;
    EXPECT_TRUE(store.BenchJson(d.bench).has_value());
  }
}

TEST(TrialSeries, AbortEndsTheSeriesWithItsTrial) {
  TempDb db("abort");
  const std::int64_t model = StoreModel(db.path());
  RigOptions options;
  options.db_path = db.path();
  RigWorker rig(std::move(options));
  ASSERT_TRUE(rig.StartTrial(model, 1.0, true, 5).ok());  // paced: 10 s a trial
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().ticks >= 3; }));
  rig.AbortTrial();
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().job == RigJob::kIdle; }));
  const RigStatus s = rig.Status();
  EXPECT_EQ(s.series_run, 1);
  EXPECT_EQ(s.series.aborted, 1);
  EXPECT_EQ(s.series.trials, 0);
  ASSERT_TRUE(s.last_trial);
  EXPECT_EQ(s.last_trial->outcome, TrialOutcome::kAborted);
  EXPECT_FALSE(s.estopped);
}

TEST(GamepadEStop, LatchesWhileIdleAndReleasesOnlyThroughReleaseStop) {
  TempDb db("idle");
  std::atomic<bool> pressed{false};
  std::atomic<int> polls{0};
  RigOptions options;
  options.db_path = db.path();
  options.gamepad = std::make_unique<FakeGamepad>(pressed, polls);
  RigWorker rig(std::move(options));
  ASSERT_TRUE(WaitUntil([&] { return polls > 3; }));  // polled while idle
  EXPECT_FALSE(rig.Status().estopped);
  pressed = true;
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().estopped; }));
  EXPECT_TRUE(rig.Status().held_ok);
  pressed = false;
  const int seen = polls;
  ASSERT_TRUE(WaitUntil([&] { return polls > seen + 3; }));
  EXPECT_TRUE(rig.Status().estopped);  // letting the button go releases nothing
  EXPECT_EQ(rig.StartRecording(-1.0, true).code(), StatusCode::kEstop);
  ASSERT_TRUE(rig.ReleaseStop().ok());
  EXPECT_FALSE(rig.Status().estopped);
}

TEST(GamepadEStop, EndsAKeyboardDemoCutShortAndLatches) {
  TempDb db("demo");
  std::atomic<bool> pressed{false};
  std::atomic<int> polls{0};
  RigOptions options;
  options.db_path = db.path();
  options.gamepad = std::make_unique<FakeGamepad>(pressed, polls);
  RigWorker rig(std::move(options));
  ASSERT_TRUE(rig.StartRecording(-1.0, false).ok());
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().ticks >= 3; }));
  pressed = true;
  ASSERT_TRUE(WaitUntil([&] {
    const RigStatus s = rig.Status();
    return s.job == RigJob::kIdle && s.last_demo.has_value();
  }));
  const RigStatus s = rig.Status();
  EXPECT_TRUE(s.estopped);
  EXPECT_EQ(s.last_demo->status, DemoStatus::kCutShort);
}

TEST(GamepadEStop, DuringASeriesEndsTheTrialEStoppedAndNothingFurtherStarts) {
  TempDb db("trial");
  ASSERT_GT(StoreModel(db.path()), 0);
  std::atomic<bool> pressed{false};
  std::atomic<int> polls{0};
  ConsoleOptions options;
  options.db_path = db.path();
  options.gamepad = std::make_unique<FakeGamepad>(pressed, polls);
  ConsoleApp app(std::move(options));
  app.HandleKey('4');
  app.HandleKey(kKeyUp);  // the count field (the last)
  app.HandleKey(kKeyRight);
  app.HandleKey(kKeyRight);  // 3 trials per Enter
  app.HandleKey(kKeyEnter);  // paced: a trial takes 10 s
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kTrial && app.snapshot().ticks >= 3;
  }));
  pressed = true;
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kIdle && app.snapshot().series_run == 1;
  }));
  pressed = false;
  EXPECT_TRUE(app.snapshot().estopped);  // the header turns red: the console latched
  ASSERT_TRUE(app.snapshot().last_trial);
  EXPECT_EQ(app.snapshot().last_trial->outcome, TrialOutcome::kEstopped);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  app.Refresh();
  EXPECT_EQ(app.snapshot().job, RigJob::kIdle);  // the series' next trial never starts
  EXPECT_EQ(app.snapshot().series_run, 1);
  const std::string text = app.Draw().Text();
  EXPECT_NE(text.find("1 trial: 0/0 success (1 e-stopped, not counted)"), std::string::npos)
      << text;
  // r (rerun) is refused under the latch with the usual reason; R then y releases.
  app.HandleKey('r');
  EXPECT_EQ(app.snapshot().notice, kEstopRefusal);
  app.HandleKey('R');
  app.HandleKey('y');
  app.Refresh();
  EXPECT_FALSE(app.snapshot().estopped);
  app.Shutdown();
  db::Store store(db.path());
  EXPECT_EQ(store.ListTrials().size(), 1u);
}

// Issue 22, 1: a stop latched by the gamepad, not a key, cancels the open
// question too: a y typed after it answers nothing.
TEST(GamepadEStop, CancelsTheConsolesOpenQuestion) {
  TempDb db("question");
  std::atomic<bool> pressed{false};
  std::atomic<int> polls{0};
  ConsoleOptions options;
  options.db_path = db.path();
  options.gamepad = std::make_unique<FakeGamepad>(pressed, polls);
  ConsoleApp app(std::move(options));
  app.HandleKey('2');
  app.HandleKey('r');
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kRecording;
  }));
  app.HandleKey('q');
  ASSERT_EQ(app.snapshot().question.kind, Question::Kind::kQuit);
  pressed = true;
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().estopped;
  }));
  EXPECT_FALSE(app.snapshot().question.open());
  EXPECT_EQ(app.snapshot().notice, "E-STOP: quit cancelled");
  EXPECT_TRUE(app.HandleKey('y'));  // answers nothing: the console stays open
  app.Shutdown();
}

// The Station's joints stayed at a stopped trial's pose through every later
// trial until Home: the stopped trial's scene stayed the preview, as only a
// job ended under the stop replaced it. The preview is now each job's scene.
TEST(TrialSeries, AfterAStoppedTrialTheJointsFollowTheLaterTrials) {
  TempDb db("joints");
  const std::int64_t model = StoreModel(db.path());
  RigOptions options;
  options.db_path = db.path();
  RigWorker rig(std::move(options));
  ASSERT_TRUE(rig.StartTrial(model, 1.0, true).ok());  // paced: time to stop it
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().ticks >= 10; }));
  rig.EmergencyStop();
  ASSERT_TRUE(WaitUntil([&] { return rig.Status().job == RigJob::kIdle; }));
  const Joints held = rig.Status().held;
  ASSERT_TRUE(rig.ReleaseStop().ok());
  for (int i = 0; i < 2; ++i) {  // two later trials, to the end, fast
    ASSERT_TRUE(WaitUntil([&] { return rig.StartTrial(model, -1.0, false).ok(); }));
    ASSERT_TRUE(WaitUntil([&] {
      const RigStatus s = rig.Status();
      return s.job == RigJob::kIdle && s.last_trial && s.last_trial->id == 2 + i;
    }));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // idle preview ticks
  const RigStatus s = rig.Status();
  ASSERT_TRUE(s.joints_ok);
  EXPECT_NE(s.joints, held) << "the joints still show the stopped trial's pose";
}

/// A console on the sim with a gamepad whose e-stop the test presses, and a
/// clock the test sets (notices expire by it).
struct ClockedConsole {
  explicit ClockedConsole(const std::string& db) {
    ConsoleOptions options;
    options.db_path = db;
    options.gamepad = std::make_unique<FakeGamepad>(pressed, polls);
    options.now = [this] { return now; };
    app = std::make_unique<ConsoleApp>(std::move(options));
  }
  std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now();
  std::atomic<bool> pressed{false};
  std::atomic<int> polls{0};
  std::unique_ptr<ConsoleApp> app;
};

// A notice stayed on every screen until the next key: now it is its screen's
// and expires after kNoticeLife.
TEST(ConsoleNotice, ANoticeIsItsScreensAndExpires) {
  TempDb db("notice-life");
  ClockedConsole c(db.path());
  ConsoleApp& app = *c.app;
  app.HandleKey('2');
  app.HandleKey(kKeyLeft);  // refused while idle, with the reason
  app.Refresh();
  EXPECT_EQ(app.snapshot().notice, "not recording: r starts a demo");
  c.now += kNoticeLife - std::chrono::seconds(1);
  app.Refresh();
  EXPECT_EQ(app.snapshot().notice, "not recording: r starts a demo");
  c.now += std::chrono::seconds(1);
  app.Refresh();
  EXPECT_EQ(app.snapshot().notice, "");
  app.HandleKey(kKeyLeft);
  app.HandleKey('1');  // another screen: it is not Station's
  app.Refresh();
  EXPECT_EQ(app.snapshot().notice, "");
  EXPECT_FALSE(app.Draw().Text().find("not recording") != std::string::npos);
  app.Shutdown();
}

// "trial running: a aborts" stayed after the trial ended: a refused key's
// reason now lasts only while the refusal holds (the clock stands still here).
TEST(ConsoleNotice, ARefusalGoesWhenTheStateItDescribesEnds) {
  TempDb db("notice-refusal");
  ClockedConsole c(db.path());
  ConsoleApp& app = *c.app;
  app.HandleKey('2');
  app.HandleKey('r');
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kRecording;
  }));
  app.HandleKey('n');  // refused while recording
  app.Refresh();
  EXPECT_EQ(app.snapshot().notice, "recording: the placement changes after Enter or d");
  c.pressed = true;  // the gamepad's stop ends the demo: no key, no command
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kIdle && app.snapshot().estopped;
  }));
  EXPECT_EQ(app.snapshot().notice, "");
  app.Shutdown();
}

// The operator's case: "trial running: a aborts" (a refused form key during
// a trial) stayed on screen after the trial had ended.
TEST(ConsoleNotice, TrialRunningAAbortsGoesWhenTheTrialEnds) {
  TempDb db("notice-trial");
  StoreModel(db.path());
  ClockedConsole c(db.path());
  ConsoleApp& app = *c.app;
  app.HandleKey('4');
  app.Refresh();
  app.HandleKey(kKeyEnter);  // a real-time trial: 10 s
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kTrial;
  }));
  app.HandleKey(kKeyRight);
  app.Refresh();
  EXPECT_EQ(app.snapshot().notice, "trial running: a aborts");
  EXPECT_NE(app.Draw().Text().find("trial running: a aborts"), std::string::npos);
  c.pressed = true;  // the gamepad's stop ends it: no key, no command, no time passes
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kIdle;
  }));
  EXPECT_EQ(app.snapshot().notice, "");
  EXPECT_EQ(app.Draw().Text().find("trial running: a aborts"), std::string::npos);
  app.Shutdown();
}

// The quit question froze its frame count while recording went on: it is
// now drawn from the state each frame.
TEST(ConsoleNotice, TheQuitQuestionCountsTheFramesAsTheyAreRecorded) {
  TempDb db("quit-count");
  ClockedConsole c(db.path());
  ConsoleApp& app = *c.app;
  app.HandleKey('2');
  app.HandleKey('r');
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().job == RigJob::kRecording && app.snapshot().ticks > 0;
  }));
  app.HandleKey('q');
  app.Refresh();
  ASSERT_EQ(app.snapshot().question.kind, Question::Kind::kQuit);
  const std::string asked = app.snapshot().question.text;
  ASSERT_TRUE(WaitUntil([&] {
    app.Refresh();
    return app.snapshot().question.text != asked;
  }));
  EXPECT_EQ(app.snapshot().question.text, QuitQuestion(app.snapshot()));
  EXPECT_EQ(app.snapshot().notice, "");  // the question is on the modal line only
  app.HandleKey('n');
  app.Refresh();
  EXPECT_EQ(app.snapshot().notice, "quit cancelled");
  app.Shutdown();
}

}  // namespace
}  // namespace bc::app::console
