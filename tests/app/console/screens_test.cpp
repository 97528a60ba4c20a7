// Screen logic headless: key sequences -> commands, state and view models.
#include "app/console/screens.hpp"

#include <gtest/gtest.h>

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
  s.models = {{1, ActionRep::kDelta, 2, 1e-3, 0, 0}, {2, ActionRep::kPosition, 4, 2e-3, 3, 5}};
  return s;
}

TEST(Keys, EmergencyStopAndQuitOnEveryScreen) {
  for (int i = 0; i < kScreenCount; ++i) {
    const auto id = static_cast<ScreenId>(i);
    EXPECT_EQ(MapKey(id, ' '), Action::kEmergencyStop);
    EXPECT_EQ(MapKey(id, 'q'), Action::kQuit);
    const std::string help = HelpLine(id, 80);
    EXPECT_EQ(help.rfind("SPC E-STOP", 0), 0u) << help;
    EXPECT_LE(help.size(), 80u);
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
  EXPECT_EQ(HandleGlobal(Action::kGoTrials, ScreenId::kStation, out)->target, ScreenId::kTrials);
  EXPECT_EQ(HandleGlobal(Action::kPrevScreen, ScreenId::kStation, out)->target, ScreenId::kReports);
  EXPECT_EQ(HandleGlobal(Action::kQuit, ScreenId::kTrain, out)->kind, KeyResult::kClosed);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(HandleGlobal(Action::kEmergencyStop, ScreenId::kTrain, out)->kind, KeyResult::kChanged);
  EXPECT_NE(Find<cmd::EmergencyStop>(out), nullptr);
  EXPECT_FALSE(HandleGlobal(Action::kRecord, ScreenId::kCollect, out).has_value());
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
  c.HandleKey(Action::kStopKeep, s, out);
  ASSERT_NE(Find<cmd::StopRecording>(out), nullptr);
  EXPECT_TRUE(Find<cmd::StopRecording>(out)->keep);
  EXPECT_EQ(c.offset(), 1.0);
  ASSERT_NE(Find<cmd::SetPlacement>(out), nullptr);
  EXPECT_EQ(Find<cmd::SetPlacement>(out)->offset, 1.0);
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
  EXPECT_NE(text.find("> left             5         0         0"), std::string::npos) << text;
  ASSERT_EQ(v.images.size(), 2u);
  EXPECT_EQ(v.images[1].caption, "reference left");
}

TEST(Collect, NextCyclesThroughNeverDemonstratedOffsets) {
  CollectScreen c;
  StationSnapshot s = Idle();
  std::vector<Command> out;
  for (int i = 0; i < 3; ++i) c.HandleKey(Action::kNextPlacement, s, out);
  EXPECT_EQ(c.offset(), 0.0);
  EXPECT_EQ(PlacementLabel(c.offset()), "+0.00");
}

TEST(Train, FormBuildsThePlan) {
  TrainScreen t;
  StationSnapshot s = Idle();  // 10 complete demos: train part 8
  std::vector<Command> out;
  // representation -> both; demos -> sweep (one step left of 1 wraps to the sweep)
  t.HandleKey(Action::kValueDown, s, out);  // rep: delta -> both
  t.HandleKey(Action::kFieldDown, s, out);
  for (int i = 0; i < 7; ++i) t.HandleKey(Action::kValueUp, s, out);  // demos: 8 -> sweep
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
  EXPECT_NE(Find<cmd::CancelTraining>(out), nullptr);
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
  EXPECT_NE(t.Draw(s).Text().find("model 2 position N=4   test   2.00e-3  success 3/5"),
            std::string::npos)
      << t.Draw(s).Text();
}

TEST(Reports, ExportNamesTheFileAfterTheFormat) {
  ReportsScreen r;
  StationSnapshot s;
  std::vector<Command> out;
  r.HandleKey(Action::kExport, s, out);
  ASSERT_NE(Find<cmd::Export>(out), nullptr);
  EXPECT_EQ(Find<cmd::Export>(out)->format, reports::Format::kCsv);
  EXPECT_EQ(Find<cmd::Export>(out)->path, "table1.csv");
  r.HandleKey(Action::kValueUp, s, out);
  EXPECT_EQ(r.path(), "table1.tex");
  r.HandleKey(Action::kValueUp, s, out);
  EXPECT_EQ(r.path(), "table1.md");
  s.table1_preview = "Demo Count | Delta\n2 | 1/2\n";
  EXPECT_NE(r.Draw(s).Text().find("2 | 1/2"), std::string::npos);
}

TEST(Station, ShowsEmergencyStopAndFault) {
  StationScreen st;
  StationSnapshot s = Idle();
  s.estopped = true;
  s.last_fault = "ssc32: no reply";
  const std::string text = st.Draw(s).Text();
  EXPECT_NE(text.find("EMERGENCY STOP"), std::string::npos);
  EXPECT_NE(text.find("last fault: ssc32: no reply"), std::string::npos);
  EXPECT_NE(text.find("right                    5         1         0"), std::string::npos) << text;
}

}  // namespace
}  // namespace bc::app::console
