// Screen logic headless: key sequences -> commands, state and view models.
#include "app/console/screens/screens.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

namespace bc::app::console {
namespace {

template <class T>
const T* Find(const std::vector<Command>& out) {
  for (const Command& c : out) {
    if (const T* t = std::get_if<T>(&c)) return t;
  }
  return nullptr;
}

StationSnapshot Idle() {
  StationSnapshot s;
  s.demos = {{"left", 5, 0, 0, 0}, {"right", 5, 1, 0, 0}};
  s.models = {{1, ActionRep::kDelta, 2, 1e-3, {0, 0}, {}},
              {2, ActionRep::kPosition, 4, 2e-3, {3, 5}, {}}};
  return s;
}

TEST(Keys, EmergencyStopAndQuitOnEveryScreen) {
  for (int i = 0; i < kScreenCount; ++i) {
    const auto id = static_cast<ScreenId>(i);
    EXPECT_EQ(MapKey(id, ' '), Action::kEmergencyStop);
    EXPECT_EQ(MapKey(id, 'q'), Action::kQuit);
    const std::string help = HelpLine(id, 80);
    EXPECT_EQ(help.rfind("SPC:STOP", 0), 0u) << help;
    EXPECT_LE(DisplayWidth(help), 80);
  }
}

TEST(Keys, ScreenBindingsWinOverGlobalOnes) {
  EXPECT_EQ(MapKey(ScreenId::kCollect, 'd'), Action::kDiscardRerecord);
  EXPECT_EQ(MapKey(ScreenId::kCollect, kKeyLeft), Action::kBaseLeft);
  EXPECT_EQ(MapKey(ScreenId::kTrain, kKeyLeft), Action::kValueDown);
  EXPECT_EQ(MapKey(ScreenId::kTrials, 'n'), Action::kScoreFailure);
  EXPECT_EQ(MapKey(ScreenId::kCollect, 'n'), Action::kNextPlacement);
  EXPECT_FALSE(MapKey(ScreenId::kStation, 'z').has_value());
}

TEST(Global, SwitchesScreensAndStopsTheArm) {
  std::vector<Command> out;
  const StationSnapshot s = Idle();
  EXPECT_EQ(HandleGlobal(Action::kGoTrials, ScreenId::kStation, s, out)->target, ScreenId::kTrials);
  EXPECT_EQ(HandleGlobal(Action::kPrevScreen, ScreenId::kStation, s, out)->target,
            ScreenId::kReports);
  EXPECT_EQ(HandleGlobal(Action::kQuit, ScreenId::kTrain, s, out)->kind, KeyResult::kClosed);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(HandleGlobal(Action::kEmergencyStop, ScreenId::kTrain, s, out)->kind,
            KeyResult::kChanged);
  EXPECT_NE(Find<cmd::EmergencyStop>(out), nullptr);
  EXPECT_FALSE(HandleGlobal(Action::kRecord, ScreenId::kCollect, s, out).has_value());
}

TEST(Collect, RecordStopKeepAlternatesPlacement) {
  CollectScreen c;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  EXPECT_EQ(c.HandleKey(Action::kBaseLeft, s, out).kind, KeyResult::kUnchanged);  // idle: no motion
  EXPECT_TRUE(out.empty());
  c.HandleKey(Action::kRecord, s, out);
  ASSERT_NE(Find<cmd::StartRecording>(out), nullptr);
  EXPECT_EQ(Find<cmd::StartRecording>(out)->offset, -1.0);
  EXPECT_FALSE(Find<cmd::StartRecording>(out)->expert);
  out.clear();
  s.job = RigJob::kRecording;
  c.HandleKey(Action::kBaseLeft, s, out);
  ASSERT_NE(Find<cmd::Teleop>(out), nullptr);
  EXPECT_EQ(Find<cmd::Teleop>(out)->joint, 0);
  EXPECT_EQ(Find<cmd::Teleop>(out)->direction, 1.0);
  out.clear();
  EXPECT_EQ(c.HandleKey(Action::kRecord, s, out).kind, KeyResult::kUnchanged);  // already recording
  s.closures = 1;  // closed once, centred
  s.centred_closures = 1;
  c.HandleKey(Action::kStopKeep, s, out);
  ASSERT_NE(Find<cmd::StopRecording>(out), nullptr);
  EXPECT_TRUE(Find<cmd::StopRecording>(out)->keep);
  // The side follows once the kept demo is seen, as for an expert demo.
  EXPECT_EQ(c.offset(), -1.0);
  EXPECT_FALSE(c.Observe(s));
  s.job = RigJob::kIdle;
  s.last_demo = DemoInfo{};
  s.last_demo->id = 11;
  s.last_demo->placement = "left";
  s.last_demo->status = DemoStatus::kComplete;
  EXPECT_TRUE(c.Observe(s));
  EXPECT_EQ(c.offset(), 1.0);
  EXPECT_FALSE(c.Observe(s));  // the same demo moves it once
  EXPECT_EQ(c.offset(), 1.0);
}

// Enter kept a demo that never closed as complete, without a word: now it
// asks, and only y keeps it (the console answers y with StopRecording).
TEST(Collect, KeepingADemoThatNeverClosedWhileCentredAsksFirst) {
  CollectScreen c;
  StationSnapshot s = Idle();
  s.job = RigJob::kRecording;
  for (const auto& [closures, centred, says] :
       {std::tuple{0, 0, "never closed"}, std::tuple{2, 0, "closed only off centre"},
        std::tuple{0, -1, "never closed"}}) {
    s.closures = closures;
    s.centred_closures = centred;
    std::vector<Command> out;
    c.HandleKey(Action::kStopKeep, s, out);
    EXPECT_EQ(Find<cmd::StopRecording>(out), nullptr) << says;
    const cmd::Ask* ask = Find<cmd::Ask>(out);
    ASSERT_NE(ask, nullptr) << says;
    EXPECT_EQ(ask->question.kind, Question::Kind::kKeepUnclosed);
    EXPECT_NE(ask->question.text.find(says), std::string::npos) << ask->question.text;
    EXPECT_NE(ask->question.text.find("y/n"), std::string::npos);
  }
  // On the real arm nothing tells where the plant was: one closure is enough.
  s.closures = 1;
  s.centred_closures = -1;
  std::vector<Command> out;
  c.HandleKey(Action::kStopKeep, s, out);
  EXPECT_NE(Find<cmd::StopRecording>(out), nullptr);
}

// A kept demo can be excluded (and included again) from the console, with
// a reason; both ask.
TEST(Collect, XAsksToExcludeTheLastDemoWithItsReasonAndAgainToIncludeIt) {
  CollectScreen c;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  EXPECT_NE(c.Refusal(Action::kExcludeDemo, s), "");  // no demo yet
  EXPECT_EQ(MapKey(ScreenId::kCollect, 'X'), Action::kExcludeDemo);
  s.last_demo = DemoInfo{};
  s.last_demo->id = 12;
  s.last_demo->status = DemoStatus::kComplete;
  s.last_demo_closures = 1;
  s.last_demo_centred = 0;
  c.HandleKey(Action::kExcludeDemo, s, out);
  const cmd::Ask* ask = Find<cmd::Ask>(out);
  ASSERT_NE(ask, nullptr);
  EXPECT_EQ(ask->question.kind, Question::Kind::kExcludeDemo);
  EXPECT_EQ(ask->question.demo_id, 12);
  EXPECT_EQ(ask->question.reason, "at the console: closed only off centre");
  EXPECT_NE(ask->question.text.find("exclude demo 12"), std::string::npos);
  out.clear();
  s.last_demo->excluded = DemoInfo::Exclusion{"x", 1};
  c.HandleKey(Action::kExcludeDemo, s, out);
  ASSERT_NE(Find<cmd::Ask>(out), nullptr);
  EXPECT_EQ(Find<cmd::Ask>(out)->question.kind, Question::Kind::kIncludeDemo);
  s.job = RigJob::kRecording;
  EXPECT_NE(c.Refusal(Action::kExcludeDemo, s), "");
}

// After a restart the next side was always left: now the side with fewer
// complete demos.
TEST(Collect, ANewSessionStartsOnTheSideWithFewerCompleteDemos) {
  CollectScreen c;
  StationSnapshot s = Idle();
  s.demos = {{"left", 6, 0, 0, 0}, {"right", 5, 0, 0, 0}};
  EXPECT_TRUE(c.Observe(s));
  EXPECT_EQ(c.offset(), 1.0);
  CollectScreen tie;
  s.demos = {{"left", 5, 0, 0, 0}, {"right", 5, 0, 0, 0}};
  EXPECT_FALSE(tie.Observe(s));
  EXPECT_EQ(tie.offset(), -1.0);
}

TEST(Collect, AfterKeepNextSideAppliesToExpertDemosAndNotToCutShortOnes) {
  CollectScreen c;
  StationSnapshot s = Idle();
  c.Observe(s);
  s.last_demo = DemoInfo{};
  s.last_demo->id = 3;
  s.last_demo->placement = "left";
  s.last_demo->status = DemoStatus::kCutShort;  // redo at the same place
  EXPECT_FALSE(c.Observe(s));
  EXPECT_EQ(c.offset(), -1.0);
  s.last_demo->id = 4;  // an expert demo kept: next side, the same rule
  s.last_demo->status = DemoStatus::kComplete;
  EXPECT_TRUE(c.Observe(s));
  EXPECT_EQ(c.offset(), 1.0);
  EXPECT_NE(c.Draw(s).Text().find("after keep: next side"), std::string::npos);
  std::vector<Command> out;
  c.HandleKey(Action::kPickOffset, s, out);  // an intermediate offset stays after keep
  s.last_demo->id = 5;
  s.last_demo->placement = PlacementLabel(c.offset());
  EXPECT_FALSE(c.Observe(s));
  EXPECT_NE(c.Draw(s).Text().find("after keep: stays"), std::string::npos);
}

TEST(Collect, DiscardRerecordKeepsPlacementAndExpertIsSimOnly) {
  CollectScreen c;
  StationSnapshot s = Idle();
  s.job = RigJob::kRecording;
  std::vector<Command> out;
  c.HandleKey(Action::kDiscardRerecord, s, out);
  ASSERT_NE(Find<cmd::StopRecording>(out), nullptr);
  EXPECT_FALSE(Find<cmd::StopRecording>(out)->keep);
  EXPECT_TRUE(Find<cmd::StopRecording>(out)->rerecord);
  EXPECT_EQ(c.offset(), -1.0);
  out.clear();
  s.job = RigJob::kIdle;
  s.sim = false;
  EXPECT_EQ(c.HandleKey(Action::kExpertDemo, s, out).kind, KeyResult::kUnchanged);
  s.sim = true;
  c.HandleKey(Action::kExpertDemo, s, out);
  ASSERT_NE(Find<cmd::StartRecording>(out), nullptr);
  EXPECT_TRUE(Find<cmd::StartRecording>(out)->expert);
}

// b steps the sim demos' bench (bench:1 first), shown in the header; not
// while recording, and not on hardware, where the bench is the real one.
TEST(Collect, BenchStepsFromBench1AndIsSimOnly) {
  CollectScreen c;
  StationSnapshot s = Idle();
  s.sim = true;
  EXPECT_EQ(c.bench().Id(), "bench:1");
  EXPECT_NE(c.Draw(s).Text().find("bench bench:1"), std::string::npos);
  EXPECT_EQ(MapKey(ScreenId::kCollect, 'b'), Action::kNextBench);
  EXPECT_NE(c.Draw(s).Text().find("b bench"), std::string::npos);  // the key's only label
  std::vector<Command> out;
  c.HandleKey(Action::kNextBench, s, out);
  ASSERT_NE(Find<cmd::SetBench>(out), nullptr);
  EXPECT_EQ(Find<cmd::SetBench>(out)->bench.Id(), "bench:2");
  EXPECT_NE(c.Draw(s).Text().find("bench bench:2"), std::string::npos);
  for (std::size_t i = 1; i < BenchChoices().size(); ++i) c.HandleKey(Action::kNextBench, s, out);
  EXPECT_EQ(c.bench().Id(), "bench:1");  // wraps round through randomised
  EXPECT_NE(std::find(BenchChoices().begin(), BenchChoices().end(), sim::Bench::Randomised()),
            BenchChoices().end());
  out.clear();
  s.job = RigJob::kRecording;
  EXPECT_EQ(c.HandleKey(Action::kNextBench, s, out).kind, KeyResult::kUnchanged);
  s.job = RigJob::kIdle;
  s.sim = false;
  EXPECT_EQ(c.HandleKey(Action::kNextBench, s, out).kind, KeyResult::kUnchanged);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(c.Draw(s).Text().find("bench bench:"), std::string::npos);
}

TEST(Collect, ViewShowsCountsTimerAndBothPanels) {
  CollectScreen c;
  StationSnapshot s = Idle();
  s.since_last_demo_s = 12.34;
  DemoInfo d;
  d.id = 7;
  d.placement = "left";
  d.status = DemoStatus::kComplete;
  d.frame_count = 48;
  d.achieved_hz = 9.96;
  s.last_demo = d;
  const View v = c.Draw(s);
  const std::string text = v.Text();
  EXPECT_NE(text.find("placement left"), std::string::npos);
  EXPECT_NE(text.find("reset timer 12.3 s"), std::string::npos);
  EXPECT_NE(text.find("demo 7 left complete, 48 frames, 10.0 Hz"), std::string::npos);
  EXPECT_NE(text.find("> left           5         0         0"), std::string::npos) << text;
  ASSERT_EQ(v.images.size(), 2u);
  EXPECT_EQ(v.images[1].caption, "reference left");
}

TEST(Collect, NTogglesTheSideAndPPicksAnIntermediateOffset) {
  CollectScreen c;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  c.HandleKey(Action::kNextPlacement, s, out);
  EXPECT_EQ(c.offset(), 1.0);
  c.HandleKey(Action::kNextPlacement, s, out);
  EXPECT_EQ(c.offset(), -1.0);
  c.HandleKey(Action::kNextPlacement, s, out);
  EXPECT_EQ(c.offset(), 1.0);
  c.HandleKey(Action::kPickOffset, s, out);
  EXPECT_EQ(c.offset(), -0.5);
  c.HandleKey(Action::kPickOffset, s, out);
  EXPECT_EQ(PlacementLabel(c.offset()), "+0.00");
  c.HandleKey(Action::kPickOffset, s, out);
  c.HandleKey(Action::kPickOffset, s, out);  // wraps among the intermediate ones
  EXPECT_EQ(c.offset(), -0.5);
  c.HandleKey(Action::kNextPlacement, s, out);  // n: back to a side
  EXPECT_EQ(c.offset(), -1.0);
  ASSERT_NE(Find<cmd::SetPlacement>(out), nullptr);
  EXPECT_EQ(MapKey(ScreenId::kCollect, 'p'), Action::kPickOffset);
}

TEST(Collect, ARecordingInProgressIsNotCountedAsCutShort) {
  CollectScreen c;
  StationSnapshot s = Idle();
  s.demos = {{"left", 5, 0, 1, 1}, {"right", 5, 0, 0, 0}};  // one cut short, one being recorded
  s.job = RigJob::kRecording;
  s.recording_placement = "left";
  const std::string text = c.Draw(s).Text();
  // " +1": the demo being recorded, within the 46 columns beside two panels.
  const std::string row = "> left           5         0         1    0 +1";
  EXPECT_NE(text.find(row + "\n"), std::string::npos) << text;
  EXPECT_LE(row.size(), 46u);
  s.job = RigJob::kIdle;  // an orphan of an earlier session is cut short
  EXPECT_NE(c.Draw(s).Text().find("> left           5         0         2"), std::string::npos);
}

TEST(Collect, LiveViewHasACentreCrosshairAndKeysNameTheirJoints) {
  CollectScreen c;
  const View v = c.Draw(Idle());
  ASSERT_EQ(v.images.size(), 2u);
  EXPECT_TRUE(v.images[0].crosshair);
  EXPECT_FALSE(v.images[1].crosshair);
  std::string help;
  for (const Line& l : HelpOverlay(ScreenId::kCollect, nullptr)) help += l.Text() + "\n";
  EXPECT_NE(help.find("Left/Right: base"), std::string::npos) << help;
  EXPECT_NE(help.find("Up/Down: wrist"), std::string::npos) << help;
  EXPECT_NE(help.find("PgUp/PgDn: shoulder"), std::string::npos) << help;
  EXPECT_NE(help.find("Home/End: elbow"), std::string::npos) << help;
}

/// `n` complete demos of `frames` frames, alternating left and right.
std::vector<PoolDemo> Pool(int n, int frames = 41) {
  std::vector<PoolDemo> pool;
  for (int i = 0; i < n; ++i) pool.push_back({i + 1, i % 2 == 0 ? -1.0 : 1.0, frames});
  return pool;
}

TEST(Train, FormBuildsThePlan) {
  TrainScreen t;
  StationSnapshot s = Idle();  // 10 complete demos: train part 8
  s.pool = Pool(10);
  std::vector<Command> out;
  // representation -> both; demos -> sweep (the sweep follows the largest count, 8)
  t.HandleKey(Action::kValueDown, s, out);  // rep: delta -> both
  t.HandleKey(Action::kFieldDown, s, out);
  t.HandleKey(Action::kValueUp, s, out);  // demos: 8 -> sweep
  t.HandleKey(Action::kFieldDown, s, out);
  for (int i = 0; i < 4; ++i) t.HandleKey(Action::kValueDown, s, out);  // epochs 30 -> 2
  const auto plan = t.Plan(s);
  ASSERT_EQ(plan.size(), 6u);  // N = 2, 4, 8 x delta, position
  EXPECT_EQ(plan[0].demos, 2);
  EXPECT_EQ(plan[0].rep, ActionRep::kDelta);
  EXPECT_EQ(plan[1].rep, ActionRep::kPosition);
  EXPECT_EQ(plan[5].demos, 8);
  EXPECT_EQ(plan[0].epochs, 2);
  EXPECT_TRUE(out.empty());
  t.HandleKey(Action::kStart, s, out);
  ASSERT_NE(Find<cmd::StartTraining>(out), nullptr);
  EXPECT_EQ(Find<cmd::StartTraining>(out)->plan.size(), 6u);
  EXPECT_NE(t.Draw(s).Text().find("sweep 2 4 8"), std::string::npos) << t.Draw(s).Text();
}

TEST(Train, DemoCountOnlyTakesValuesTheSplitCanServe) {
  TrainScreen t;
  StationSnapshot s = Idle();
  s.pool = Pool(10);  // 80/10/10: 8 train, 1 val, 1 test
  EXPECT_EQ(MaxTrainDemos(s.pool), 8);
  EXPECT_EQ(TrainScreen::DemoChoices(s), (std::vector<int>{1, 2, 3, 4, 6, 8, 0}));
  std::vector<Command> out;
  t.HandleKey(Action::kFieldDown, s, out);  // demos
  for (int i = 0; i < 20; ++i) {
    t.HandleKey(Action::kValueUp, s, out);
    const int n = t.demos(s);
    EXPECT_TRUE(n == 0 || (n >= 1 && n <= 8)) << n;
  }
  s.pool = Pool(7);  // 80/10/10 of 7: 5 train; the 8 wanted shows as 5, the most
  TrainScreen fresh;
  EXPECT_EQ(fresh.demos(s), 5);
  EXPECT_EQ(fresh.Plan(s).front().demos, 5);
  EXPECT_NE(fresh.Draw(s).Text().find("< 5 >"), std::string::npos) << fresh.Draw(s).Text();
  s.pool = Pool(2);  // cannot be split
  EXPECT_TRUE(fresh.Plan(s).empty());
  std::vector<Command> start;
  Dispatch(fresh, Action::kStart, s, start);
  EXPECT_EQ(Find<cmd::StartTraining>(start), nullptr);
  ASSERT_NE(Find<cmd::Notice>(start), nullptr);
  EXPECT_NE(Find<cmd::Notice>(start)->text.find("need 3+"), std::string::npos);
}

TEST(Train, ShowsTheEpochsThatWillRun) {
  // 8 demos of 41 frames: 40 windows in runs of 16 from a random phase, 3 runs
  // (9 phases of 16) or 4: 3.44 on average, 27.5 runs, 14 steps an epoch; 300
  // steps need 22 epochs.
  const std::vector<PoolDemo> pool = Pool(10);
  EXPECT_EQ(StepsPerEpoch(pool, 8), 14);
  EXPECT_EQ(EpochsRun(30, 0, 300, 14), 30);  // without patience: every epoch
  EXPECT_EQ(EpochsRun(10, 0, 300, 14), 22);
  // With patience the most is the same; it may stop earlier.
  EXPECT_EQ(EpochsRun(30, 10, 300, 14), 30);
  EXPECT_EQ(EpochsRun(10, 10, 300, 14), 22);
  TrainScreen t;
  StationSnapshot s = Idle();
  s.pool = pool;
  std::vector<Command> out;
  t.HandleKey(Action::kFieldDown, s, out);
  t.HandleKey(Action::kFieldDown, s, out);  // epochs
  t.HandleKey(Action::kValueDown, s, out);  // 30 -> 20
  t.HandleKey(Action::kValueDown, s, out);  // 20 -> 10
  EXPECT_NE(t.Draw(s).Text().find("< 10 (up to ~22: min 300 steps) >"), std::string::npos)
      << t.Draw(s).Text();
}

TEST(Train, CancelOnlyWhileRunningAndProgressIsDrawn) {
  TrainScreen t;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  EXPECT_EQ(t.HandleKey(Action::kCancel, s, out).kind, KeyResult::kUnchanged);
  s.train.running = true;
  s.train.job = 1;
  s.train.jobs = 2;
  s.train.what = "delta N=2";
  s.train.progress = {2, 4, 5, 10, 0.5, 0.001, 42.0};
  s.train.losses = {1.0, 0.5, 0.25};
  EXPECT_EQ(t.HandleKey(Action::kStart, s, out).kind, KeyResult::kUnchanged);
  t.HandleKey(Action::kCancel, s, out);
  // c asks first (issue 22): the console cancels only on y.
  EXPECT_EQ(Find<cmd::CancelTraining>(out), nullptr);
  ASSERT_NE(Find<cmd::Ask>(out), nullptr);
  EXPECT_EQ(Find<cmd::Ask>(out)->question.kind, Question::Kind::kCancelTraining);
  EXPECT_EQ(Find<cmd::Ask>(out)->question.text,
            "cancel training delta N=2 at 38% (epoch 2/4) and lose it? y/n");
  const std::string text = t.Draw(s).Text();
  EXPECT_NE(text.find("[###########...................]  38%"), std::string::npos) << text;
  EXPECT_NE(text.find("ETA 42.0 s"), std::string::npos);
  EXPECT_NE(text.find("█▃▁"), std::string::npos);
}

TEST(Trials, StartsNewestModelAndScoresOnlyWhenAsked) {
  TrialsScreen t;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  EXPECT_EQ(t.HandleKey(Action::kScoreSuccess, s, out).kind, KeyResult::kUnchanged);
  t.HandleKey(Action::kStart, s, out);
  ASSERT_NE(Find<cmd::StartTrial>(out), nullptr);
  EXPECT_EQ(Find<cmd::StartTrial>(out)->model_id, 2);
  EXPECT_EQ(Find<cmd::StartTrial>(out)->offset, -1.0);
  out.clear();
  s.job = RigJob::kTrial;
  const std::string starting = t.Draw(s).Text();  // taken, no step yet
  EXPECT_NE(starting.find("STARTING"), std::string::npos) << starting;
  EXPECT_EQ(starting.find("RUNNING"), std::string::npos) << starting;
  s.ticks = 7;
  s.closures = 1;
  const std::string running = t.Draw(s).Text();
  EXPECT_NE(running.find(" 9.3 s left   closures 1"), std::string::npos) << running;
  t.HandleKey(Action::kCancel, s, out);
  EXPECT_NE(Find<cmd::AbortTrial>(out), nullptr);
  s.job = RigJob::kIdle;
  s.awaiting_score = true;
  out.clear();
  EXPECT_EQ(t.HandleKey(Action::kStart, s, out).kind, KeyResult::kUnchanged);
  t.HandleKey(Action::kScoreFailure, s, out);
  ASSERT_NE(Find<cmd::Score>(out), nullptr);
  EXPECT_FALSE(Find<cmd::Score>(out)->success);
  EXPECT_NE(t.Draw(s).Text().find("Settled on the plant?"), std::string::npos);
}

TEST(Trials, ModelAndPlacementFields) {
  TrialsScreen t;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  t.HandleKey(Action::kValueUp, s, out);  // model: newest (2) -> wraps to 1
  t.HandleKey(Action::kFieldDown, s, out);
  t.HandleKey(Action::kValueUp, s, out);  // left -> right
  t.HandleKey(Action::kStart, s, out);
  ASSERT_NE(Find<cmd::StartTrial>(out), nullptr);
  EXPECT_EQ(Find<cmd::StartTrial>(out)->model_id, 1);
  EXPECT_EQ(Find<cmd::StartTrial>(out)->offset, 1.0);
  EXPECT_NE(t.Draw(s).Text().find("model 2 position N=4   test 2.00e-3  k/n 3/5"),
            std::string::npos)
      << t.Draw(s).Text();
}

TEST(Reports, ExportNamesTheFileAfterTheFormat) {
  ReportsScreen r;
  StationSnapshot s;
  std::vector<Command> out;
  s.models = Idle().models;
  s.export_name = "bcstation";
  r.HandleKey(Action::kExport, s, out);
  ASSERT_NE(Find<cmd::Export>(out), nullptr);
  EXPECT_EQ(Find<cmd::Export>(out)->format, reports::Format::kCsv);
  EXPECT_EQ(Find<cmd::Export>(out)->path, "exports/bcstation-table1.csv");
  r.HandleKey(Action::kValueUp, s, out);
  EXPECT_EQ(r.path(s), "exports/bcstation-table1.tex");
  r.HandleKey(Action::kValueUp, s, out);
  EXPECT_EQ(r.path(s), "exports/bcstation-table1.md");
  reports::Table1Row row;
  row.demo_count = 2;
  row.delta.models = 1;
  row.delta.test_mse = 1.5e-3;
  row.delta.success = {1, 2, 0, 0};
  s.table1 = {row};
  EXPECT_NE(r.Draw(s).Text().find("    2        -    1.50      1/2"), std::string::npos)
      << r.Draw(s).Text();
}

// The success and MSE curves beside Table I, as braille: a rising success
// curve puts delta's dots at the top-right and the bottom-left, in its colour.
TEST(Reports, ChartsDrawSuccessAndMseCurvesInBrailleWithinEightyColumns) {
  std::vector<reports::Table1Row> rows;
  for (int i = 0; i < 6; ++i) {
    reports::Table1Row row;
    row.demo_count = 2 << i;
    row.delta.test_mse = 0.3e-3 / (i + 1);
    row.position.test_mse = 12e-3 / (i + 1);
    row.delta.success = {i == 0 ? 18 : 20, 20, 0, 0};
    row.position.success = {i < 3 ? 0 : 11, 20, 0, 0};
    rows.push_back(row);
  }
  const std::vector<Line> chart = Table1Charts(rows);
  ASSERT_EQ(chart.size(), 8u);  // title, five rows of cells, the axis, the key
  bool delta_dots = false, position_dots = false;
  for (const Line& l : chart) {
    EXPECT_LE(DisplayWidth(l.Text()), 80) << l.Text();
    for (const Span& sp : l.spans) {
      // A braille cell with at least one dot: U+2801..U+28FF.
      const bool braille = sp.text.size() == 3 && sp.text[0] == '\xe2' && sp.text != "\u2800";
      if (braille && sp.style == Style::kGood) delta_dots = true;
      if (braille && sp.style == Style::kWarn) position_dots = true;
    }
  }
  EXPECT_TRUE(delta_dots);
  EXPECT_TRUE(position_dots);
  EXPECT_NE(chart.front().Text().find("success k/n"), std::string::npos);
  EXPECT_NE(chart[6].Text().find("demos (log2)"), std::string::npos);
  EXPECT_NE(chart[1].Text().find("12.00"), std::string::npos);  // the MSE axis' top
  EXPECT_TRUE(Table1Charts({}).empty());
}

// With one demo count in the results the axis read "8 ... 8" and delta and
// position shared one cell, in one colour: the count reads once, under the
// points, and the two series keep cells (and colours) of their own.
TEST(Reports, OneDemoCountReadsOnceAndTheSeriesStayApart) {
  reports::Table1Row row;
  row.demo_count = 8;
  row.delta.test_mse = 2e-3;
  row.position.test_mse = 2e-3;
  row.delta.success = {3, 4, 0, 0};
  row.position.success = {3, 4, 0, 0};
  const std::vector<Line> chart = Table1Charts({row});
  ASSERT_EQ(chart.size(), 8u);
  const std::string axis = chart[6].Text();
  EXPECT_EQ(std::count(axis.begin(), axis.end(), '8'), 2) << axis;  // once per chart
  int delta = 0, position = 0, mixed = 0;
  for (int r = 1; r <= 5; ++r) {
    for (const Span& sp : chart[r].spans) {
      const bool dots = sp.text.size() == 3 && sp.text[0] == '\xe2' && sp.text != "\u2800";
      if (!dots) continue;
      delta += sp.style == Style::kGood;
      position += sp.style == Style::kWarn;
      mixed += sp.style == Style::kNormal;
    }
  }
  EXPECT_EQ(delta, 2);  // one point on each chart
  EXPECT_EQ(position, 2);
  EXPECT_EQ(mixed, 0);
}

TEST(Station, ShowsEmergencyStopAndFault) {
  StationScreen st;
  StationSnapshot s = Idle();
  s.estopped = true;
  s.last_fault = "ssc32: no reply";
  const std::string text = st.Draw(s).Text();
  EXPECT_NE(text.find("EMERGENCY STOP"), std::string::npos);
  EXPECT_NE(text.find("last fault: ssc32: no reply"), std::string::npos);
  EXPECT_NE(text.find("right                5         1         0"), std::string::npos) << text;
}

// ---------------------------------------------------------------- E-stop
// Dispatch (screens.hpp) is what ConsoleApp runs: the shared actions and the
// stop's gate first.

StationSnapshot Stopped() {
  StationSnapshot s = Idle();
  s.estopped = true;
  s.held_ok = true;
  s.held = {0.2, -0.25, -0.25, 1.0, 0.0, 0.0};
  s.joints = s.held;
  s.joints_ok = true;
  return s;
}

std::string NoticeOf(const std::vector<Command>& out) {
  const cmd::Notice* n = Find<cmd::Notice>(out);
  return n ? n->text : "";
}

TEST(EStop, SpaceThenEnterOnTrialsStartsNothing) {
  TrialsScreen t;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  Dispatch(t, Action::kEmergencyStop, s, out);
  ASSERT_NE(Find<cmd::EmergencyStop>(out), nullptr);
  s = Stopped();
  out.clear();
  Dispatch(t, Action::kStart, s, out);
  EXPECT_EQ(Find<cmd::StartTrial>(out), nullptr);
  EXPECT_EQ(NoticeOf(out), kEstopRefusal);
  EXPECT_NE(t.Draw(s).Text().find(kEstopRefusal), std::string::npos) << t.Draw(s).Text();
}

TEST(EStop, SpaceThenRecordExpertOrTeleopStartsNothing) {
  CollectScreen c;
  StationSnapshot s = Stopped();
  for (Action a : {Action::kRecord, Action::kExpertDemo, Action::kDiscardRerecord, Action::kHome,
                   Action::kBaseLeft, Action::kGripClose}) {
    std::vector<Command> out;
    Dispatch(c, a, s, out);
    EXPECT_EQ(Find<cmd::StartRecording>(out), nullptr);
    EXPECT_EQ(Find<cmd::StopRecording>(out), nullptr);
    EXPECT_EQ(Find<cmd::Teleop>(out), nullptr);
    EXPECT_EQ(Find<cmd::Home>(out), nullptr);
    EXPECT_EQ(NoticeOf(out), kEstopRefusal) << static_cast<int>(a);
  }
  // Even with a demo still ending (the snapshot says recording), teleop is refused.
  s.job = RigJob::kRecording;
  std::vector<Command> out;
  Dispatch(c, Action::kBaseLeft, s, out);
  EXPECT_EQ(Find<cmd::Teleop>(out), nullptr);
}

TEST(EStop, HomeOnTheStationScreenIsRefused) {
  StationScreen st;
  std::vector<Command> out;
  Dispatch(st, Action::kHome, Stopped(), out);
  EXPECT_EQ(Find<cmd::Home>(out), nullptr);
  EXPECT_EQ(NoticeOf(out), kEstopRefusal);
}

TEST(EStop, TrainingContinuesUnderTheStop) {
  TrainScreen t;
  std::vector<Command> out;
  StationSnapshot s = Stopped();
  for (int i = 0; i < 10; ++i) s.pool.push_back({i + 1, i % 2 == 0 ? -1.0 : 1.0, 41});
  Dispatch(t, Action::kStart, s, out);
  EXPECT_NE(Find<cmd::StartTraining>(out), nullptr);
  EXPECT_EQ(Find<cmd::Notice>(out), nullptr);
}

TEST(EStop, ReleaseKeyAsksOnlyUnderAStop) {
  StationScreen st;
  std::vector<Command> out;
  Dispatch(st, Action::kReleaseStop, Idle(), out);
  EXPECT_EQ(Find<cmd::Ask>(out), nullptr);
  EXPECT_EQ(NoticeOf(out), "no emergency stop is latched");
  out.clear();
  Dispatch(st, Action::kReleaseStop, Stopped(), out);
  EXPECT_NE(Find<cmd::Ask>(out), nullptr);
  EXPECT_EQ(Find<cmd::ReleaseStop>(out), nullptr);  // releasing needs the y as well
  for (int i = 0; i < kScreenCount; ++i) {
    EXPECT_EQ(MapKey(static_cast<ScreenId>(i), 'R'), Action::kReleaseStop);
  }
}

TEST(EStop, StateLinesNeverSayReadyUnderAStop) {
  const StationSnapshot s = Stopped();
  const std::string collect = CollectScreen().Draw(s).Text();
  EXPECT_EQ(collect.find("ready"), std::string::npos) << collect;
  EXPECT_NE(collect.find("state   E-STOP latched: R releases"), std::string::npos) << collect;
  const std::string station = StationScreen().Draw(s).Text();
  EXPECT_NE(station.find("status  E-STOP latched: R releases"), std::string::npos) << station;
  EXPECT_EQ(station.find("idle"), std::string::npos) << station;
}

// The joints are the board's read-back (the SSC-32U's QP, or the simulated
// board's ramp): the commanded pulse, never the servo's angle, so a stalled
// servo reads as arrived. The panel says so.
TEST(Station, JointsAreLabelledCommandedNotMeasured) {
  StationSnapshot s = Idle();
  s.joints_ok = true;
  const std::string label = "commanded, not measured: a stalled servo reads as arrived";
  for (const bool sim : {false, true}) {
    s.sim = sim;
    for (const std::string& text :
         {StationScreen().Draw(s).Text(), CollectScreen().Draw(s).Text()}) {
      EXPECT_NE(text.find("joints  " + std::string(label)), std::string::npos) << text;
    }
  }
}

// The software stop depends on USB and the process: on hardware, the first
// stop says it is a controlled stop and what the emergency stop is.
TEST(EStop, FirstStopOnHardwareSaysItIsAControlledStop) {
  StationSnapshot s = Stopped();
  s.sim = false;
  s.stops = 1;
  const std::string wide = EstopBanner(s, 240);
  EXPECT_NE(wide.find("a controlled stop"), std::string::npos) << wide;
  EXPECT_NE(wide.find("cutting servo power (VS)"), std::string::npos) << wide;
  EXPECT_NE(wide.find("held at base +0.20"), std::string::npos) << wide;
  EXPECT_LE(EstopBanner(s, 80).size(), 80u);
  const std::string body = StationScreen().Draw(s).Text();
  EXPECT_NE(body.find("a controlled stop"), std::string::npos) << body;
  s.stops = 2;  // said once
  EXPECT_EQ(EstopBanner(s, 240).find("controlled"), std::string::npos);
  s.stops = 1;
  s.sim = true;  // the simulator has no power to cut
  EXPECT_EQ(EstopBanner(s, 240).find("controlled"), std::string::npos);
}

TEST(EStop, BannerSaysWhatTheArmDidWithinTheWidth) {
  StationSnapshot s = Stopped();
  EXPECT_EQ(EstopBanner(Idle(), 120), "");
  EXPECT_EQ(EstopBanner(s, 120),
            "E-STOP: held at base +0.20 shoulder -0.25 elbow -0.25 wrist +1.00 rotate +0.00 "
            "grip +0.00 | R releases");
  const std::string narrow = EstopBanner(s, 80);
  EXPECT_EQ(narrow,
            "E-STOP: held at base +0.20 shld -0.25 elbw -0.25 wrst +1.00 rot +0.00 grip +0.00");
  EXPECT_LE(narrow.size(), 80u);
  s.question = {Question::Kind::kReleaseStop, "release?", "kept"};
  EXPECT_NE(EstopBanner(s, 120).find("release? y/n"), std::string::npos);
  s.held_ok = false;
  s.stop_failed = true;
  s.estop_fault = "ssc32 /dev/ttyUSB0: port closed";
  EXPECT_EQ(
      EstopBanner(s, 200).rfind("E-STOP: the stop FAILED (ssc32 /dev/ttyUSB0: port closed)", 0),
      0u);
  EXPECT_LE(EstopBanner(s, 40).size(), 40u);
}

}  // namespace
}  // namespace bc::app::console

namespace bc::app::console {
namespace {

StationSnapshot WithTrial(TrialOutcome outcome) {
  StationSnapshot s = Idle();
  TrialInfo t;
  t.id = 9;
  t.model_id = 2;
  t.offset = 0.5;
  t.placement = PlacementLabel(0.5);
  t.seed = 77;
  t.outcome = outcome;
  t.scorer = "auto";
  s.last_trial = t;
  return s;
}

TEST(Trials, CountFieldIsBoundedAndGoesWithEnter) {
  TrialsScreen t;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  t.HandleKey(Action::kFieldUp, s, out);  // the count, last of the form
  for (int i = 0; i < 60; ++i) t.HandleKey(Action::kValueUp, s, out);
  EXPECT_NE(t.Draw(s).Text().find("< 50 >"), std::string::npos) << t.Draw(s).Text();
  for (int i = 0; i < 100; ++i) t.HandleKey(Action::kValueDown, s, out);
  EXPECT_NE(t.Draw(s).Text().find("< 1 >"), std::string::npos);
  t.HandleKey(Action::kValueUp, s, out);
  t.HandleKey(Action::kValueUp, s, out);
  out.clear();
  t.HandleKey(Action::kStart, s, out);
  ASSERT_NE(Find<cmd::StartTrial>(out), nullptr);
  EXPECT_EQ(Find<cmd::StartTrial>(out)->count, 3);
  EXPECT_FALSE(Find<cmd::StartTrial>(out)->seed.has_value());
  EXPECT_NE(t.Draw(s).Text().find("Enter starts 3 10.0 s trials"), std::string::npos);
}

TEST(Trials, SeriesSummaryHasKnWilsonAndWhatWasNotCounted) {
  EXPECT_EQ(SeriesSummary(5, {3, 4, 1, 0}),
            "5 trials: 3/4 success [0.30, 0.95] (1 aborted, not counted)");
  TrialsScreen t;
  StationSnapshot s = WithTrial(TrialOutcome::kSuccess);
  s.series_total = 5;
  s.series_run = 5;
  s.series = {3, 4, 1, 0};
  EXPECT_NE(
      t.Draw(s).Text().find("series  5 trials: 3/4 success [0.30, 0.95] (1 aborted, not counted)"),
      std::string::npos)
      << t.Draw(s).Text();
}

TEST(Trials, HardwareSeriesWaitsForThePlantAndEnterGoesOn) {
  TrialsScreen t;
  StationSnapshot s = Idle();
  s.sim = false;
  s.job = RigJob::kTrial;
  s.awaiting_placement = true;
  s.series_total = 3;
  s.series_run = 1;
  s.series_offset = 1.0;
  const View v = t.Draw(s);
  EXPECT_NE(v.Text().find("trial 2/3: place the plant like the reference, then press Enter"),
            std::string::npos)
      << v.Text();
  ASSERT_EQ(v.images.size(), 2u);
  EXPECT_EQ(v.images[1].caption, "reference right");
  std::vector<Command> out;
  Dispatch(t, Action::kStart, s, out);
  EXPECT_NE(Find<cmd::ContinueSeries>(out), nullptr);
  EXPECT_EQ(Find<cmd::StartTrial>(out), nullptr);
  out.clear();
  Dispatch(t, Action::kCancel, s, out);  // a ends the series
  EXPECT_NE(Find<cmd::AbortTrial>(out), nullptr);
}

TEST(Trials, AnAbortedTrialIsNotCountedAndRRerunsItsScene) {
  TrialsScreen t;
  StationSnapshot s = WithTrial(TrialOutcome::kAborted);
  const std::string text = t.Draw(s).Text();
  EXPECT_NE(text.find("not counted in k/n"), std::string::npos) << text;
  EXPECT_NE(text.find("r reruns this scene"), std::string::npos) << text;
  std::vector<Command> out;
  Dispatch(t, Action::kRerun, s, out);
  const cmd::StartTrial* rerun = Find<cmd::StartTrial>(out);
  ASSERT_NE(rerun, nullptr);
  EXPECT_EQ(rerun->model_id, 2);
  EXPECT_EQ(rerun->offset, 0.5);
  EXPECT_EQ(rerun->count, 1);
  EXPECT_EQ(rerun->seed, std::optional<std::uint64_t>(77));

  // Under a latched stop the rerun is refused with the stop's reason.
  s = WithTrial(TrialOutcome::kEstopped);
  s.estopped = true;
  out.clear();
  Dispatch(t, Action::kRerun, s, out);
  EXPECT_EQ(Find<cmd::StartTrial>(out), nullptr);
  ASSERT_NE(Find<cmd::Notice>(out), nullptr);
  EXPECT_EQ(Find<cmd::Notice>(out)->text, kEstopRefusal);

  // A counted trial is not rerun.
  s = WithTrial(TrialOutcome::kFailure);
  out.clear();
  Dispatch(t, Action::kRerun, s, out);
  EXPECT_EQ(Find<cmd::StartTrial>(out), nullptr);
  ASSERT_NE(Find<cmd::Notice>(out), nullptr);
  EXPECT_EQ(Find<cmd::Notice>(out)->text, "the last trial counted: Enter starts a new one");
  const std::vector<Line> help = HelpOverlay(ScreenId::kTrials, nullptr);
  bool listed = false;
  for (const Line& l : help) listed = listed || l.Text().rfind("r        rerun", 0) == 0;
  EXPECT_TRUE(listed);
}

TEST(StoredText, ControlCharactersInStoredTextRenderEscaped) {
  StationSnapshot s = WithTrial(TrialOutcome::kAborted);
  s.last_trial->placement = "left\x1b[2J";
  s.last_trial->fault = "port\x1b]0;owned\x07 gone";
  s.last_trial->scorer = "op\r\n";
  s.recent_trials = {*s.last_trial};
  DemoInfo d;
  d.id = 4;
  d.placement = "right\x1b[31m";
  d.status = DemoStatus::kCutShort;
  s.last_demo = d;
  s.demos = {{"x\x1b[H", 1, 0, 0, 0}};
  s.last_fault =
      "store: \x9b"
      "2J";
  s.notice = "\x1b[?1049l";
  s.teleop = "pad\x08";
  TrialsScreen trials;
  CollectScreen collect;
  StationScreen station;
  for (const View& v : {trials.Draw(s), collect.Draw(s), station.Draw(s)}) {
    const std::string text = v.Text();
    for (const unsigned char c : text) {
      EXPECT_TRUE(c == '\n' || c >= 0x20) << "control character " << int(c) << " in\n" << text;
      EXPECT_NE(c, 0x7f);
    }
  }
  EXPECT_NE(trials.Draw(s).Text().find("left\\x1b[2J"), std::string::npos) << trials.Draw(s).Text();
  EXPECT_NE(collect.Draw(s).Text().find("right\\x1b[31m"), std::string::npos);
  EXPECT_NE(station.Draw(s).Text().find("x\\x1b[H"), std::string::npos);
}

TEST(Reports, TablePreviewFitsEightyColumnsWithTheNoteWrapped) {
  ReportsScreen r;
  StationSnapshot s = Idle();
  for (int n : {1, 8, 64}) {
    reports::Table1Row row;
    row.demo_count = n;
    row.delta.models = row.position.models = 3;
    row.delta.train_mse = row.position.train_mse = 0.123456;
    row.delta.test_mse = row.position.test_mse = 1.5;
    row.delta.success = {12, 30, 1, 1};
    row.position.success = {30, 30, 2, 0};
    s.table1.push_back(row);
  }
  const View v = r.Draw(s);
  std::string all;
  for (const Line& l : v.lines) {
    EXPECT_LE(DisplayWidth(l.Text()), ReportsScreen::kPreviewWidth) << l.Text();
    all += l.Text() + " ";
  }
  EXPECT_NE(all.find("   64   123.46 1500.00    12/30"), std::string::npos) << v.Text();
  EXPECT_NE(
      all.find("Aborted and e-stopped trials are not counted in k/n (1 demo delta: 1 aborted, "
               "1 e-stopped; 1 demo position: 2 aborted;"),
      std::string::npos)
      << v.Text();
}

}  // namespace
}  // namespace bc::app::console
