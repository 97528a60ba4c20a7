#include "drivers/sim/expert_teleop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "engine/trial_rules.hpp"
#include "tests/drivers/sim/episode.hpp"

namespace bc::sim {
namespace {

using testing::Episode;
using testing::RunExpertEpisode;

class ExpertPlacement : public ::testing::TestWithParam<double> {};

TEST_P(ExpertPlacement, DemosCloseOnceEndCentredAndPassTheTrialRule) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Episode ep = RunExpertEpisode(GetParam(), seed);
    ASSERT_TRUE(ep.stopped) << "seed " << seed;
    EXPECT_GE(ep.steps.size(), std::abs(GetParam()) == 1.0 ? 30u : 15u) << "seed " << seed;
    EXPECT_LE(ep.steps.size(), 90u) << "seed " << seed;
    const TrialScore score = ScoreTrial(ep.steps);
    ASSERT_EQ(score.closures.size(), 1u) << "seed " << seed;
    EXPECT_EQ(score.outcome, TrialOutcome::kSuccess)
        << "seed " << seed << " reason " << ToString(score.reason);
    EXPECT_TRUE(IsCentred(*ep.steps.back().truth)) << "seed " << seed;
    EXPECT_GE(ep.steps.back().joints[kGripper], kGripperCloseAbove);
    // Stop comes one to two seconds after the closure: the jaws finish
    // shutting, the operator sees it and presses Stop a little later.
    const int after = ep.steps.back().index - score.closures.front().step;
    EXPECT_GE(after, 8);
    EXPECT_LE(after, 22);
  }
}

INSTANTIATE_TEST_SUITE_P(LeftRightAndBetween, ExpertPlacement,
                         ::testing::Values(-1.0, 1.0, -0.5, 0.0, 0.6));

TEST(ExpertTeleop, TurnsTowardThePlantsSide) {
  const Episode left = RunExpertEpisode(-1.0, 3);
  const Episode right = RunExpertEpisode(1.0, 3);
  EXPECT_GT(left.steps.back().joints[0], 0.3);
  EXPECT_LT(right.steps.back().joints[0], -0.3);
}

TEST(ExpertTeleop, SticksStayWithinTheGamepadsFullDeflection) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Episode ep = RunExpertEpisode(seed % 2 ? -1.0 : 1.0, seed);
    for (std::size_t t = 0; t + 1 < ep.steps.size(); ++t) {
      for (int j = 0; j < kJointCount; ++j) {
        const double v = (ep.steps[t].command[j] - ep.steps[t].joints[j]) / kTickSeconds;
        EXPECT_LE(std::abs(v), ExpertTeleop::FullStick()[j] + 1e-9)
            << "seed " << seed << " tick " << t << " joint " << j;
      }
    }
  }
}

// Habits over many operators: how often each shows up is the rate
// docs/simulator.md gives.
TEST(ExpertTeleop, HabitsAppearAtTheirDocumentedRates) {
  int wrong = 0, nudge = 0;
  std::set<int> reaction, hold, stop;
  std::vector<int> holds;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    const ExpertStyle s = ExpertStyle::FromSeed(seed);
    wrong += s.wrong_start;
    nudge += s.nudge_joint >= 0;
    if (s.nudge_joint >= 0) {
      EXPECT_TRUE(s.nudge_joint == 1 || s.nudge_joint == 2);
      EXPECT_GE(std::abs(s.nudge_push), 0.3);
    }
    reaction.insert(s.reaction_ticks);
    hold.insert(s.hold_ticks);
    holds.push_back(s.hold_ticks);
    stop.insert(s.stop_ticks);
    EXPECT_GE(s.accept_px, 1.5);
    EXPECT_LE(s.accept_px, 3.0);
  }
  EXPECT_NEAR(wrong / 1000.0, 0.10, 0.03);
  EXPECT_NEAR(nudge / 1000.0, 0.30, 0.05);
  EXPECT_EQ(reaction, (std::set<int>{2, 3}));
  EXPECT_EQ(*hold.begin(), 1);
  EXPECT_GE(*hold.rbegin(), 8);  // right-skewed: a few long hesitations
  std::nth_element(holds.begin(), holds.begin() + 500, holds.end());
  EXPECT_TRUE(holds[500] == 3 || holds[500] == 4) << holds[500];
  EXPECT_EQ(*stop.begin(), 6);
  EXPECT_EQ(*stop.rbegin(), 14);
}

std::uint64_t FirstSeedWhere(bool (*want)(const ExpertStyle&)) {
  for (std::uint64_t seed = 1;; ++seed) {
    if (want(ExpertStyle::FromSeed(seed))) return seed;
  }
}

TEST(ExpertTeleop, AWrongStartTurnsAwayFirstThenCorrects) {
  const std::uint64_t seed = FirstSeedWhere([](const ExpertStyle& s) { return s.wrong_start; });
  const Episode ep = RunExpertEpisode(-1.0, seed);  // plant on the left: base +
  ASSERT_TRUE(ep.stopped);
  double first = 0.0;
  for (const TrialStep& s : ep.steps) {
    first = s.command[kBase] - s.joints[kBase];
    if (first != 0.0) break;
  }
  EXPECT_LT(first, 0.0) << "seed " << seed;
  EXPECT_GT(ep.steps.back().joints[kBase], 0.3);
  EXPECT_EQ(ScoreTrial(ep.steps).outcome, TrialOutcome::kSuccess);
}

TEST(ExpertTeleop, ShoulderOrElbowMovesOnlyForOperatorsWithThatHabit) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const ExpertStyle style = ExpertStyle::FromSeed(seed);
    const Episode ep = RunExpertEpisode(1.0, seed);
    int moved[kJointCount] = {};
    for (const TrialStep& s : ep.steps) {
      for (int j = 1; j <= 2; ++j) moved[j] += s.command[j] != s.joints[j];
    }
    for (int j = 1; j <= 2; ++j) {
      if (style.nudge_joint == j) {
        EXPECT_EQ(moved[j], style.nudge_ticks) << "seed " << seed << " joint " << j;
      } else {
        EXPECT_EQ(moved[j], 0) << "seed " << seed << " joint " << j;
      }
    }
    EXPECT_EQ(ScoreTrial(ep.steps).outcome, TrialOutcome::kSuccess) << "seed " << seed;
  }
}

// Stop-and-go: the base stick is let go and pushed again, not held at a
// creeping speed; over left/right demos most have more than one base move.
TEST(ExpertTeleop, BaseMovesInSeparatePushesAndTaps) {
  int demos = 0, multi = 0, reversals = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Episode ep = RunExpertEpisode(seed % 2 ? -1.0 : 1.0, seed);
    int moves = 0;
    bool moving = false;
    double last = 0.0;
    bool reversed = false;
    for (const TrialStep& s : ep.steps) {
      const double v = s.command[kBase] - s.joints[kBase];
      if (v != 0.0 && !moving) ++moves;
      if (v != 0.0 && last != 0.0 && (v > 0) != (last > 0)) reversed = true;
      if (v != 0.0) last = v;
      moving = v != 0.0;
    }
    ++demos;
    multi += moves >= 2;
    reversals += reversed;
  }
  EXPECT_GE(multi, demos * 2 / 3);  // 28 of 40 when written
  // Some overshoot and come back; most do not (aiming movements mostly undershoot).
  EXPECT_GT(reversals, demos / 5);
  EXPECT_LT(reversals, demos * 4 / 5);
}

TEST(ExpertTeleop, SameSeedIsDeterministicDifferentSeedDiffers) {
  const Episode a = RunExpertEpisode(-1.0, 21);
  const Episode b = RunExpertEpisode(-1.0, 21);
  const Episode c = RunExpertEpisode(-1.0, 22);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].joints, b.steps[i].joints);
    EXPECT_EQ(a.frames[i], b.frames[i]);
  }
  bool differs = a.steps.size() != c.steps.size();
  for (std::size_t i = 0; !differs && i < a.steps.size(); ++i) {
    differs = a.steps[i].joints != c.steps[i].joints || a.frames[i] != c.frames[i];
  }
  EXPECT_TRUE(differs);
  EXPECT_NE(a.frames[0], c.frames[0]);
}

// One seed, run twice: every recorded step (joints, command, ground truth)
// and every frame is byte-identical, for both placements.
TEST(ExpertTeleop, OneSeedGivesByteIdenticalDemos) {
  for (double offset : {-1.0, 1.0}) {
    const Episode a = RunExpertEpisode(offset, 4242);
    const Episode b = RunExpertEpisode(offset, 4242);
    ASSERT_TRUE(a.stopped);
    ASSERT_EQ(a.steps.size(), b.steps.size());
    ASSERT_EQ(a.frames.size(), b.frames.size());
    for (std::size_t i = 0; i < a.steps.size(); ++i) {
      ASSERT_EQ(a.steps[i].joints, b.steps[i].joints) << "step " << i;
      ASSERT_EQ(a.steps[i].command, b.steps[i].command) << "step " << i;
      ASSERT_TRUE(a.steps[i].truth == b.steps[i].truth) << "step " << i;
      ASSERT_EQ(a.frames[i].rgb, b.frames[i].rgb) << "frame " << i;
    }
  }
}

TEST(ExpertTeleop, KeepsPressingStopOnceDone) {
  VirtualClock clock;
  SimWorld world(1.0, 4, clock);
  ExpertTeleop expert(world, 4);
  const Episode ep = RunExpertEpisode(1.0, 4);
  ASSERT_TRUE(ep.stopped);
  // Drive a fresh expert through the same number of ticks, then poll more.
  TeleopCommand cmd;
  for (std::size_t t = 0; t < ep.steps.size() + 5; ++t) {
    expert.Poll(cmd);
    testing::DriveOneTick(world, cmd);
    clock.WaitNextTick();
  }
  EXPECT_TRUE(cmd.Has(kButtonStop));
  EXPECT_EQ(cmd.velocity, Joints{});
  EXPECT_EQ(expert.phase(), ExpertTeleop::Phase::kDone);
}

}  // namespace
}  // namespace bc::sim
