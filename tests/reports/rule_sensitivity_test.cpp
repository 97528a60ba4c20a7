// The reasons table and the rule's sensitivity from trials with real step
// logs: what each counts comes from the rule's own code on the steps.
#include <gtest/gtest.h>

#include "engine/trial_rules.hpp"
#include "reports/format.hpp"
#include "reports/table1.hpp"

namespace bc::reports {
namespace {

// 60 steps: the plant `dx` px right of centre from step 20 on, the base
// still except a `jump` rad move every other step from 20 on, one closure
// at step 41 (the gripper crosses closed there).
std::vector<TrialStep> Steps(double dx, double jump) {
  std::vector<TrialStep> log(60);
  for (int t = 0; t < 60; ++t) {
    TrialStep& s = log[t];
    s.index = t;
    s.t_ms = 100 * t;
    s.joints[kBase] = t >= 20 && t % 2 ? jump : 0.0;
    s.joints[kGripper] = t >= 40 ? 1.1 * std::min(1, t - 39) : 0.0;
    s.truth = GroundTruth{kImageCentrePx + (t >= 20 ? dx : 30.0), kImageCentrePx, 1.0, s.joints};
  }
  return log;
}

ReportData Data() {
  ReportData d;
  ModelRecord m;
  m.id = 1;
  m.rep = ActionRep::kPosition;
  m.train_demo_ids = {1, 2, 3, 4};
  d.models.push_back(m);
  // (dx px, jump rad) of four trials at each demonstrated placement.
  const std::pair<double, double> scenes[] = {{1.0, 0.0}, {4.0, 0.0}, {1.0, 0.04}, {8.0, 0.1}};
  std::int64_t id = 0;
  for (double offset : {-1.0, 1.0}) {
    for (const auto& [dx, jump] : scenes) {
      TrialInfo t;
      t.id = ++id;
      t.model_id = 1;
      t.offset = offset;
      t.placement = PlacementLabel(offset);
      t.scorer = "auto";
      t.rule = SuccessRule{};
      const std::vector<TrialStep> steps = Steps(offset < 0 ? -dx : dx, jump);
      const TrialScore score = ScoreTrial(steps, TrialEnd::kRan, *t.rule);
      t.outcome = score.outcome;
      t.reason = score.reason;
      t.closures = score.closures;
      t.judgement = score.judgement;
      d.rescored[t.id] = RescoreOverGrid(t, steps);
      d.trials.push_back(t);
    }
  }
  return d;
}

TEST(Reasons, SplitTheRejectionsAndReportWhatTheRuleMeasuredPerPlacement) {
  const std::vector<ReasonRow> rows = BuildReasons(Data());
  ASSERT_EQ(rows.size(), 2u);  // 4 demos, position, left and right
  for (const ReasonRow& r : rows) {
    SCOPED_TRACE(r.offset);
    EXPECT_EQ(r.demo_count, 4);
    EXPECT_EQ(r.cell.success.successes, 2);  // 1 px and 4 px, still
    EXPECT_EQ(r.cell.not_settled, 1);        // centred, 0.04 rad moves
    EXPECT_EQ(r.cell.not_centred, 1);        // 8 px off, moving too: centring is judged first
    EXPECT_EQ(r.cell.measured, 4);
    ASSERT_TRUE(r.cell.median_dx_px && r.cell.max_settle_rad);
    EXPECT_DOUBLE_EQ(*r.cell.median_dx_px, r.offset * 2.5);  // the one-sided error shows its side
    EXPECT_DOUBLE_EQ(*r.cell.max_settle_rad, 0.1);
    EXPECT_EQ(r.cell.base_largest, 2);  // the two that moved moved the base
  }
  const std::string text = RenderReasons(rows, Format::kTable);
  EXPECT_NE(text.find("-2.5"), std::string::npos);
  EXPECT_NE(text.find("+2.5"), std::string::npos);
}

TEST(RuleSensitivity, ScoresTheStoredStepsAgainUnderEachTolerance) {
  const ReportData data = Data();
  const std::vector<RuleRow> rows = BuildRuleSensitivity(data);
  ASSERT_EQ(rows.size(), std::size(kSensitivityCentrePx));
  const auto at = [&](double centre, std::size_t settle) {
    for (const RuleRow& r : rows) {
      if (r.centre_px == centre) return r.by_settle.at(settle).successes;
    }
    return -1;
  };
  // Settle thresholds 0.01 .. 0.15 and none; centring 3 .. 10 px.
  EXPECT_EQ(at(3.0, 1), 2);   // 1 px still; 4 px is off centre at 3 px
  EXPECT_EQ(at(5.0, 1), 4);   // as stored: 1 px and 4 px, still
  EXPECT_EQ(at(5.0, 3), 6);   // 0.05 rad lets the 0.04 moves settle
  EXPECT_EQ(at(10.0, 5), 8);  // 0.15 rad and 10 px take every trial
  EXPECT_EQ(at(10.0, 6), 8);
  for (const RuleRow& r : rows) EXPECT_EQ(r.by_settle.front().trials, 8);
  const std::string text = RenderRuleSensitivity(rows, RulesOf(data), Format::kTable);
  EXPECT_NE(text.find("4/8*"), std::string::npos);  // the stored rule's cell
}

}  // namespace
}  // namespace bc::reports

namespace bc::reports {
namespace {

// Three training runs that agree and three that disagree pool to the same
// 30/60; only the interval over runs and trials tells them apart.
TEST(ClusterBootstrap, WidensWhenTheTrainingRunsDisagree) {
  const auto agree = ClusterBootstrap({{10, 20}, {10, 20}, {10, 20}});
  const auto disagree = ClusterBootstrap({{0, 20}, {20, 20}, {10, 20}});
  ASSERT_TRUE(agree && disagree);
  SuccessCount pooled;
  pooled.successes = 30;
  pooled.trials = 60;
  const double wilson = pooled.WilsonHigh() - pooled.WilsonLow();
  // Agreeing runs: about the binomial's width (trials are the only noise).
  EXPECT_NEAR(agree->high - agree->low, wilson, 0.1 * wilson);
  EXPECT_LT(agree->low, 0.5);
  EXPECT_GT(agree->high, 0.5);
  // Disagreeing runs: a rate anywhere from about a third to two thirds is
  // one redraw of the runs away.
  EXPECT_GT(disagree->high - disagree->low, 1.5 * wilson);
  EXPECT_LE(disagree->low, 0.2);
  EXPECT_GE(disagree->high, 0.8);
  // A fixed seed: the same data gives the same interval.
  const auto again = ClusterBootstrap({{0, 20}, {20, 20}, {10, 20}});
  EXPECT_EQ(again->low, disagree->low);
  EXPECT_EQ(again->high, disagree->high);
  EXPECT_FALSE(ClusterBootstrap({}));
  EXPECT_FALSE(ClusterBootstrap({{0, 0}}));  // a model without scored trials
  const auto all = ClusterBootstrap({{20, 20}, {20, 20}});
  EXPECT_EQ(all->low, 1.0);  // no failure anywhere: nothing to redraw
}

}  // namespace
}  // namespace bc::reports
