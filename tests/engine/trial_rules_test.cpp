#include "engine/trial_rules.hpp"

#include <gtest/gtest.h>

namespace bc {
namespace {

// A hand-made 100-step log: the arm turns for `settle_at` steps, then holds
// still on the plant; the gripper closes at each step in `close_at` (ramping
// to closed over 3 steps) and opens again 10 steps later.
std::vector<TrialStep> Log(int settle_at, std::vector<int> close_at, int steps = 100) {
  std::vector<TrialStep> log(steps);
  for (int t = 0; t < steps; ++t) {
    TrialStep& s = log[t];
    s.index = t;
    s.t_ms = 100 * t;
    s.joints[0] = 0.04 * std::min(t, settle_at);
    const bool centred = t >= settle_at;
    s.truth = GroundTruth{centred ? 32.5 : 60.0, 31.0, centred ? 1.0 : 0.4, std::nullopt};
    double g = 0.0;
    for (int c : close_at) {
      if (t >= c && t < c + 10) g = std::min(1.1, 0.4 * (t - c + 1));
    }
    s.joints[kGripper] = g;
  }
  return log;
}

TEST(TrialRules, NoClosureFails) {
  const TrialScore s = ScoreTrial(Log(30, {}));
  EXPECT_EQ(s.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(s.reason, FailureReason::kNoClosure);
  EXPECT_TRUE(s.closures.empty());
}

TEST(TrialRules, OneClosureWhileSettledSucceeds) {
  const TrialScore s = ScoreTrial(Log(30, {45}));
  EXPECT_EQ(s.outcome, TrialOutcome::kSuccess);
  ASSERT_EQ(s.closures.size(), 1u);
  EXPECT_EQ(s.closures[0].step, 46);  // 0.4, 0.8 -> crosses 0.8 on the second step
  EXPECT_EQ(s.closures[0].t_ms, 4600);
}

TEST(TrialRules, LateSingleClosureSucceeds) {
  EXPECT_EQ(ScoreTrial(Log(30, {88})).outcome, TrialOutcome::kSuccess);
}

TEST(TrialRules, SecondClosureFails) {
  const TrialScore s = ScoreTrial(Log(30, {45, 70}));
  EXPECT_EQ(s.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(s.reason, FailureReason::kRepeatedClosure);
  EXPECT_EQ(s.closures.size(), 2u);
}

// The two ways one closure is rejected are two reasons, and the judgement
// says what the rule measured: an off-centre closure while the arm still
// turns is kNotCentred (checked first), with its offset and its 0.04 rad step.
TEST(TrialRules, ClosureBeforeCentredIsNotCentredWithItsOffset) {
  const TrialScore s = ScoreTrial(Log(30, {10}));
  EXPECT_EQ(s.reason, FailureReason::kNotCentred);
  ASSERT_TRUE(s.judgement && s.judgement->dx_px && s.judgement->settle_step_rad);
  EXPECT_DOUBLE_EQ(*s.judgement->dx_px, 60.0 - kImageCentrePx);
  EXPECT_DOUBLE_EQ(*s.judgement->dy_px, 31.0 - kImageCentrePx);
  EXPECT_DOUBLE_EQ(*s.judgement->visible, 0.4);
  EXPECT_NEAR(*s.judgement->settle_step_rad, 0.04, 1e-12);
  EXPECT_EQ(s.judgement->settle_joint, 0);
  EXPECT_EQ(s.judgement->settled_on, SettleOn::kCommands);  // the log has no horns
}

TEST(TrialRules, ClosureWhileStillMovingIsNotSettled) {
  // Centred from step 30 but the closure comes 2 steps after the arm stopped.
  const TrialScore s = ScoreTrial(Log(30, {31}));
  EXPECT_EQ(s.reason, FailureReason::kNotSettled);
  ASSERT_TRUE(s.judgement && s.judgement->settle_step_rad);
  EXPECT_NEAR(*s.judgement->settle_step_rad, 0.04, 1e-12);
}

// Settled is judged on the physical arm where the steps have it: commands
// that jitter by 0.03 rad while the horns (lagging, smoothing) move 0.01 are
// settled on the horns and not on the commands, and the rule says which.
TEST(TrialRules, SettledIsJudgedOnTheHornsWhenTheStepsHaveThem) {
  std::vector<TrialStep> log = Log(30, {45});
  for (TrialStep& s : log) {
    Joints horns = s.joints;
    if (s.index >= 30) {
      s.joints[0] += s.index % 2 ? 0.03 : 0.0;
      horns[0] += s.index % 2 ? 0.01 : 0.0;
    }
    s.truth->horns = horns;
  }
  const TrialScore on_horns = ScoreTrial(log);
  EXPECT_EQ(on_horns.outcome, TrialOutcome::kSuccess);
  ASSERT_TRUE(on_horns.judgement && on_horns.judgement->settle_step_rad);
  EXPECT_NEAR(*on_horns.judgement->settle_step_rad, 0.01, 1e-12);
  EXPECT_EQ(on_horns.judgement->settled_on, SettleOn::kHorns);

  SuccessRule commands;
  commands.settle_on = SettleOn::kCommands;
  const TrialScore on_commands = ScoreTrial(log, TrialEnd::kRan, commands);
  EXPECT_EQ(on_commands.reason, FailureReason::kNotSettled);
  EXPECT_NEAR(*on_commands.judgement->settle_step_rad, 0.03, 1e-12);
  EXPECT_EQ(on_commands.judgement->settled_on, SettleOn::kCommands);

  // One step of the window without horns: the commands, and it says so.
  log[44].truth->horns.reset();
  EXPECT_EQ(ScoreTrial(log).judgement->settled_on, SettleOn::kCommands);
}

TEST(TrialRules, NoJudgementWithoutAClosureOrWhenAFaultEndedTheTrial) {
  EXPECT_FALSE(ScoreTrial(Log(30, {})).judgement);
  EXPECT_FALSE(ScoreTrial(Log(30, {45}), TrialEnd::kFault).judgement);
  EXPECT_TRUE(ScoreTrial(Log(30, {45, 70})).judgement);  // the first of two closures
  // A closure before the window is complete: measured where it can be.
  const TrialScore early = ScoreTrial(Log(30, {2}));
  ASSERT_TRUE(early.judgement);
  EXPECT_FALSE(early.judgement->settle_step_rad);
  EXPECT_TRUE(early.judgement->dx_px);
}

TEST(TrialRules, FaultWinsOverClosures) {
  const TrialScore s = ScoreTrial(Log(30, {45}), TrialEnd::kFault);
  EXPECT_EQ(s.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(s.reason, FailureReason::kFault);
  EXPECT_EQ(s.closures.size(), 1u);
}

TEST(TrialRules, AbortAndEstopAreTheirOwnOutcomesNotCountedInKofN) {
  const TrialScore aborted = ScoreTrial(Log(30, {45}), TrialEnd::kAborted);
  EXPECT_EQ(aborted.outcome, TrialOutcome::kAborted);
  EXPECT_EQ(aborted.reason, FailureReason::kAborted);
  const TrialScore stopped = ScoreTrialByOperator(Log(30, {45}), true, TrialEnd::kEstopped);
  EXPECT_EQ(stopped.outcome, TrialOutcome::kEstopped);
  EXPECT_EQ(stopped.reason, FailureReason::kEstop);
  EXPECT_EQ(stopped.closures.size(), 1u);  // still recorded
  EXPECT_TRUE(IsScored(TrialOutcome::kSuccess));
  EXPECT_TRUE(IsScored(TrialOutcome::kFailure));
  EXPECT_FALSE(IsScored(TrialOutcome::kAborted));
  EXPECT_FALSE(IsScored(TrialOutcome::kEstopped));
  EXPECT_FALSE(IsScored(TrialOutcome::kRunning));
}

TEST(TrialRules, StopDescriptionSaysWhatEndedTheTrial) {
  TrialInfo t;
  t.step_count = 37;
  t.outcome = TrialOutcome::kAborted;
  t.reason = FailureReason::kAborted;
  EXPECT_EQ(StopDescription(t), "by the operator after 37 steps (3.7 s)");
  t.outcome = TrialOutcome::kEstopped;
  t.reason = FailureReason::kEstop;
  EXPECT_EQ(StopDescription(t), "emergency stop after 37 steps (3.7 s)");
  t.outcome = TrialOutcome::kAborted;
  t.fault = "trial ended without Finish";
  EXPECT_EQ(StopDescription(t), "trial ended without Finish");
  t.outcome = TrialOutcome::kFailure;
  t.reason = FailureReason::kNoClosure;
  EXPECT_EQ(StopDescription(t), "");
}

TEST(TrialRules, JitterAroundThresholdIsOneClosure) {
  ClosureDetector d;
  int n = 0;
  for (double g : {0.0, 0.79, 0.81, 0.78, 0.82, 0.6, 0.9, 1.1}) n += d.Update(g) ? 1 : 0;
  EXPECT_EQ(n, 1);
  for (double g : {0.4, 0.9}) n += d.Update(g) ? 1 : 0;  // real reopen, then close again
  EXPECT_EQ(n, 2);
}

TEST(TrialRules, OperatorScoringStillCountsClosures) {
  EXPECT_EQ(ScoreTrialByOperator(Log(30, {45}), true).outcome, TrialOutcome::kSuccess);
  EXPECT_EQ(ScoreTrialByOperator(Log(30, {45}), false).reason, FailureReason::kNotSettled);
  EXPECT_EQ(ScoreTrialByOperator(Log(30, {45, 70}), true).reason, FailureReason::kRepeatedClosure);
}

}  // namespace
}  // namespace bc
