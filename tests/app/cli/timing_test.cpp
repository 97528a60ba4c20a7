// A loop that ran late is visible: `trials list` shows a wall-clock trial's
// late ticks and worst tick, `db check` lists late demos and trials without
// calling the store unhealthy.
#include <gtest/gtest.h>

#include <string>

#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::app {
namespace {

using bc::testing::Bcstation;

class CliTiming : public bc::testing::CliFixture {
 protected:
  CliTiming() : CliFixture("cli-timing") {}

  /// A late wall-clock demo, a late wall-clock trial and a virtual one.
  void MakeStore() {
    db::Store store(db_);
    DemoInfo d;
    d.placement = "left";
    d.offset = -1.0;
    d.driver = "ssc32";
    d.clock = "wall";
    d.started_ms = 1;
    auto w = store.BeginDemo(d);
    FrameRecord f;
    ASSERT_TRUE(w->Append(f).ok());
    d.status = DemoStatus::kComplete;
    d.ended_ms = 2;
    d.late_ticks = 3;
    d.worst_period_ms = 180.2;
    ASSERT_TRUE(w->Finish(d).ok());
    demo_id_ = w->id();
    w.reset();
    const std::int64_t model = store.InsertModel(ModelRecord{});
    for (const bool wall : {true, false}) {
      TrialInfo t;
      t.model_id = model;
      t.placement = "right";
      t.offset = 1.0;
      t.driver = wall ? "ssc32" : "sim";
      t.clock = wall ? "wall" : "virtual";
      t.started_ms = 1;
      auto tw = store.BeginTrial(t);
      t.ended_ms = 2;
      t.outcome = TrialOutcome::kFailure;
      t.reason = FailureReason::kNoClosure;
      t.scorer = "operator";
      t.late_ticks = wall ? 2 : 0;
      if (wall) t.worst_period_ms = 250.0;
      ASSERT_TRUE(tw->Finish(t).ok());
      (wall ? wall_trial_ : virtual_trial_) = tw->id();
    }
  }
  std::int64_t demo_id_ = 0, wall_trial_ = 0, virtual_trial_ = 0;
};

TEST_F(CliTiming, TrialsListShowsWallClockLateTicksAndWorstTick) {
  MakeStore();
  const auto r = Bcstation("trials list --db " + db_);
  ASSERT_EQ(r.code, 0) << r.out;
  std::string wall_line, virtual_line;
  std::size_t at = 0;
  while (at < r.out.size()) {
    const std::size_t end = r.out.find('\n', at);
    const std::string line = r.out.substr(at, end - at);
    const std::string id = line.substr(0, 5);
    if (id == "    " + std::to_string(wall_trial_)) wall_line = line;
    if (id == "    " + std::to_string(virtual_trial_)) virtual_line = line;
    at = end == std::string::npos ? r.out.size() : end + 1;
  }
  EXPECT_NE(wall_line.find("2 late ticks, worst tick 250 ms"), std::string::npos) << r.out;
  EXPECT_EQ(virtual_line.find("late"), std::string::npos) << r.out;
}

TEST_F(CliTiming, DbCheckListsLateRecordsAndStaysHealthy) {
  MakeStore();
  const auto r = Bcstation("db check --db " + db_);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(
      r.out.find("late: demo " + std::to_string(demo_id_) + ": 3 late ticks, worst tick 180 ms\n"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("late: trial " + std::to_string(wall_trial_) +
                       ": 2 late ticks, worst tick 250 ms\n"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("late: trial " + std::to_string(virtual_trial_)), std::string::npos);
  EXPECT_NE(r.out.find("\nhealthy\n"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace bc::app
