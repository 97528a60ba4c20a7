// Rehearsal end to end: demos and trials recorded through the real SSC-32U
// driver to the simulated board on the wall clock, each wire fault met by
// the station (the arm stopped, the record kept and marked, the arm made
// ready again), and replays of demos compared with them.
#include "app/services/rehearsal.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/services/replay.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::app {
namespace {

using namespace std::chrono_literals;

class Rehearsal : public bc::testing::CliFixture {
 protected:
  Rehearsal() : CliFixture("rehearsal") {}

  std::unique_ptr<rehearsal::RehearsalRig> Rig(std::vector<std::string> faults = {}) {
    RehearsalFlags f;
    f.baud = 115200;
    f.wire_faults = std::move(faults);
    f.bring_up_pause = 50ms;
    return OpenRehearsal(f);
  }

  /// `count` demos through the rig, the fault (if any) 1 s into the first.
  std::vector<DemoInfo> Collect(db::Store& store, rehearsal::RehearsalRig& rig,
                                std::vector<std::string>& log, std::string& failed, int count = 2) {
    return CollectRehearsalDemos(
        store, rig, count, PlacementPlan::Alternate(), 11, {}, nullptr, sim::Bench::FromSeed(1),
        sim::SimOperator::kScripted, [&log](const std::string& l) { log.push_back(l); }, &failed);
  }

  /// `count` demos, no fault: every one recorded.
  std::vector<DemoInfo> Recorded(db::Store& store, rehearsal::RehearsalRig& rig, int count) {
    std::vector<std::string> log;
    std::string failed;
    std::vector<DemoInfo> demos = Collect(store, rig, log, failed, count);
    EXPECT_TRUE(failed.empty()) << failed;
    return demos;
  }

  static bool Said(const std::vector<std::string>& log, const std::string& what) {
    for (const std::string& l : log) {
      if (l.find(what) != std::string::npos) return true;
    }
    return false;
  }

  /// The first demo cut short by the fault, its frames kept; the second complete.
  std::vector<std::string> ExpectFaultMetAndRecovered(const std::string& spec,
                                                      const std::string& fault_text) {
    db::Store store(db_);
    auto rig = Rig({spec});
    std::vector<std::string> log;
    std::string failed;
    const std::vector<DemoInfo> demos = Collect(store, *rig, log, failed);
    EXPECT_EQ(demos.size(), 2u) << failed;
    if (demos.size() != 2u) return log;
    const DemoInfo first = store.GetDemo(demos[0].id);
    EXPECT_EQ(first.status, DemoStatus::kCutShort) << spec;
    EXPECT_NE(first.fault.find(fault_text), std::string::npos) << spec << ": " << first.fault;
    EXPECT_GT(first.frame_count, 5) << "the frames before the fault are kept";
    EXPECT_EQ(static_cast<int>(store.LoadFrames(first.id).size()), first.frame_count);
    EXPECT_EQ(first.driver, kRehearsalDriver);
    EXPECT_EQ(first.clock, "wall");
    const DemoInfo second = store.GetDemo(demos[1].id);
    EXPECT_EQ(second.status, DemoStatus::kComplete) << spec << ": " << second.fault;
    EXPECT_FALSE(rig->board().Events().empty());
    return log;
  }
};

TEST_F(Rehearsal, DemosRecordThroughTheWireOnTheWallClock) {
  db::Store store(db_);
  auto rig = Rig();
  std::vector<std::string> log;
  std::string failed;
  const std::vector<DemoInfo> demos = Collect(store, *rig, log, failed);
  ASSERT_EQ(demos.size(), 2u) << failed;
  for (const DemoInfo& d : demos) {
    const DemoInfo s = store.GetDemo(d.id);
    EXPECT_EQ(s.status, DemoStatus::kComplete) << s.fault;
    EXPECT_EQ(s.driver, kRehearsalDriver);
    EXPECT_EQ(s.clock, "wall");
    EXPECT_TRUE(s.worst_period_ms.has_value());
    EXPECT_NE(s.config.find("\"rehearsal\""), std::string::npos);
  }
  EXPECT_EQ(store.GetDemo(demos[0].id).offset, -1.0);
  EXPECT_EQ(store.GetDemo(demos[1].id).offset, 1.0);
  EXPECT_TRUE(Said(log, "bringing them up")) << "the board powers up with its servos off";
}

TEST_F(Rehearsal, ALostReplyCutsTheDemoShortAndTheNextOneRecords) {
  ExpectFaultMetAndRecovered("lost-reply@1", "no reply");
}

TEST_F(Rehearsal, AGarbledReplyCutsTheDemoShortAndTheNextOneRecords) {
  ExpectFaultMetAndRecovered("garbled@1", "garbled");
}

TEST_F(Rehearsal, AnUnpluggedAdapterCutsTheDemoShortAndTheArmReconnects) {
  ExpectFaultMetAndRecovered("unplug@1+1", "vanished");
}

TEST_F(Rehearsal, ABrownOutCutsTheDemoShortAndTheServosAreBroughtUpAgain) {
  const std::vector<std::string> log = ExpectFaultMetAndRecovered("brownout@1+0.3", "");
  // As an operator would: the limp arm put at park by hand before the servos come up.
  EXPECT_TRUE(Said(log, "the limp arm put by hand at its park pose"));
  EXPECT_TRUE(Said(log, "bringing them up"));
}

TEST_F(Rehearsal, ATrialRunsThroughTheWireScoredFromTheSimulatorsTruth) {
  db::Store store(db_);
  auto rig = Rig();
  const std::vector<DemoInfo> demos = Recorded(store, *rig, 3);
  ASSERT_EQ(demos.size(), 3u);
  // Any model will do for the loop: one trained for a single epoch.
  const bc::testing::RunResult train = bc::testing::Bcstation(
      "train --db " + db_ + " --rep delta --demos 1 --epochs 1 --min-steps 1 --quiet");
  ASSERT_EQ(train.code, 0) << train.out;
  const ModelRecord model = store.GetModel(store.ListModels().back().id);
  SimTrialRequest req;
  req.offset = -1.0;
  req.seed = 5;
  req.options.steps = 20;
  const TrialResult r = RunRehearsalTrialAndStore(store, *rig, model, req, {});
  ASSERT_GT(r.info.id, 0) << r.status.what();
  const TrialInfo t = store.GetTrial(r.info.id);
  EXPECT_EQ(t.driver, kRehearsalDriver);
  EXPECT_EQ(t.clock, "wall");
  EXPECT_EQ(t.scorer, "auto");
  EXPECT_EQ(store.LoadTrialSteps(t.id).size(), 20u);
  EXPECT_TRUE(t.late_ticks.has_value());
}

TEST_F(Rehearsal, AWireFaultInATrialStopsItKeepsItsStepsAndMarksIt) {
  db::Store store(db_);
  {
    auto rig = Rig();
    ASSERT_EQ(Recorded(store, *rig, 3).size(), 3u);
  }
  const bc::testing::RunResult train = bc::testing::Bcstation(
      "train --db " + db_ + " --rep delta --demos 1 --epochs 1 --min-steps 1 --quiet");
  ASSERT_EQ(train.code, 0) << train.out;
  const ModelRecord model = store.GetModel(store.ListModels().back().id);
  auto rig = Rig({"garbled@1"});
  SimTrialRequest req;
  req.offset = 1.0;
  req.seed = 6;
  const TrialResult r = RunRehearsalTrialAndStore(store, *rig, model, req, {});
  ASSERT_GT(r.info.id, 0) << r.status.what();
  const TrialInfo t = store.GetTrial(r.info.id);
  // The station's rule (engine/trial_rules.hpp): a fault is a failure, reason fault.
  EXPECT_EQ(t.outcome, TrialOutcome::kFailure) << ToString(t.outcome);
  EXPECT_EQ(t.reason, FailureReason::kFault);
  EXPECT_NE(t.fault.find("garbled"), std::string::npos) << t.fault;
  EXPECT_GT(store.LoadTrialSteps(t.id).size(), 5u) << "the steps before the fault are kept";
  EXPECT_LT(store.LoadTrialSteps(t.id).size(), 100u);
}

TEST_F(Rehearsal, AReplayInTheSimulatorReproducesItsDemoAndIsStoredWithIt) {
  db::Store store(db_);
  const auto demos = CollectSimDemos(store, 1, PlacementPlan::At(-1.0), 3, {});
  const ReplayReport r = ReplayInSim(store, LoadReplayable(store, demos[0].id));
  EXPECT_EQ(r.info.status, "complete");
  EXPECT_EQ(r.info.demo_id, demos[0].id);
  EXPECT_EQ(r.info.frame_count, demos[0].frame_count);
  EXPECT_EQ(r.compare.frames, demos[0].frame_count);
  // The demo's own scene on the virtual clock: the same servos, noise and
  // commands, so the frames match to the last byte but for rounding.
  EXPECT_LT(r.compare.rms_rad, 1e-6);
  EXPECT_LT(r.compare.image_mean, 0.05);
  ASSERT_TRUE(r.end && r.demo_end);
  EXPECT_NEAR(r.end->centre_x, r.demo_end->centre_x, 2.0);
  EXPECT_EQ(store.LoadReplayTicks(r.info.id).size(), static_cast<std::size_t>(r.info.frame_count));
  EXPECT_NE(store.GetReplay(r.info.id).report.find("\"rms_rad\""), std::string::npos);
  // A fresh draw of the scene (other plant jitter, light, noise) differs.
  const ReplayReport fresh = ReplayInSim(store, LoadReplayable(store, demos[0].id), 999);
  EXPECT_GT(fresh.compare.image_mean, r.compare.image_mean);
  EXPECT_EQ(store.ListReplays(demos[0].id).size(), 2u);
}

TEST_F(Rehearsal, AReplayThroughTheWireTracksItsDemoWithinTheBoardsQuantum) {
  db::Store store(db_);
  auto rig = Rig();
  const std::vector<DemoInfo> demos = Recorded(store, *rig, 2);
  ASSERT_EQ(demos.size(), 2u);
  const ReplayReport r =
      ReplayInRehearsal(store, *rig, LoadReplayable(store, demos[0].id), std::nullopt, {});
  EXPECT_EQ(r.info.status, "complete") << r.info.fault;
  EXPECT_EQ(r.info.driver, kRehearsalDriver);
  EXPECT_EQ(r.compare.frames, store.GetDemo(demos[0].id).frame_count);
  // Read back through QP (10 us, 0.017 rad at 600 us/rad) on both sides.
  EXPECT_LT(r.compare.max_rad, 0.05);
  EXPECT_LT(r.compare.image_mean, 20.0);
  EXPECT_TRUE(r.info.late_ticks.has_value());
}

TEST_F(Rehearsal, AReplayStopsTheArmWhenTheStopComesAndKeepsWhatItRecorded) {
  db::Store store(db_);
  const auto demos = CollectSimDemos(store, 1, PlacementPlan::At(1.0), 4, {});
  std::atomic<bool> stop{true};
  const ReplayReport r =
      ReplayInSim(store, LoadReplayable(store, demos[0].id), std::nullopt, &stop);
  EXPECT_EQ(r.info.status, "cut_short");
  EXPECT_NE(r.info.fault.find("interrupted"), std::string::npos) << r.info.fault;
  EXPECT_EQ(store.GetReplay(r.info.id).status, "cut_short");
}

}  // namespace
}  // namespace bc::app
