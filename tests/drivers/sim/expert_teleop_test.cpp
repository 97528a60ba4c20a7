#include "drivers/sim/expert_teleop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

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
    // Stop comes about a second after the closure.
    const int after = ep.steps.back().index - score.closures.front().step;
    EXPECT_GE(after, 8);
    EXPECT_LE(after, 14);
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

TEST(ExpertTeleop, BoundedStickSpeeds) {
  VirtualClock clock;
  SimWorld world(-1.0, 8, clock);
  ExpertTeleop expert(world, 8);
  TeleopCommand prev, cmd;
  for (int t = 0; t < 60; ++t) {
    expert.Poll(cmd);
    EXPECT_LE(std::abs(cmd.velocity[0]), expert.style().base_max * 1.001);
    EXPECT_LE(std::abs(cmd.velocity[3]), expert.style().wrist_max * 1.001);
    // Ramped: no jump bigger than twice the stick acceleration per tick.
    EXPECT_LE(std::abs(cmd.velocity[0] - prev.velocity[0]),
              2 * expert.style().accel * kTickSeconds + 1e-9);
    prev = cmd;
    testing::DriveOneTick(world, cmd);
    clock.WaitNextTick();
  }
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

// The expert's habits for a seed come from the project's own distributions
// (engine/nn/rng.hpp), the same on every standard library.
TEST(ExpertTeleop, GoldenStyleForSeed21) {
  const ExpertStyle s = ExpertStyle::FromSeed(21);
  EXPECT_EQ(s.reaction_ticks, 2);
  EXPECT_DOUBLE_EQ(s.gain, 1.5373440871189219);
  EXPECT_DOUBLE_EQ(s.base_max, 0.74451527814299234);
  EXPECT_DOUBLE_EQ(s.wrist_max, 0.58958066373400009);
  EXPECT_DOUBLE_EQ(s.accel, 3.0443200108542019);
  EXPECT_DOUBLE_EQ(s.speed_jitter, 0.082759820370830073);
  EXPECT_EQ(s.hold_ticks, 9);
  EXPECT_DOUBLE_EQ(s.close_speed, 2.679280919146624);
  EXPECT_EQ(s.stop_ticks, 9);
}

TEST(ExpertTeleop, StyleIntegersStayInRangeAndReachBothEnds) {
  std::set<int> reaction, hold, stop;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const ExpertStyle s = ExpertStyle::FromSeed(seed);
    reaction.insert(s.reaction_ticks);
    hold.insert(s.hold_ticks);
    stop.insert(s.stop_ticks);
  }
  EXPECT_EQ(reaction, (std::set<int>{1, 2, 3}));
  EXPECT_EQ(hold, (std::set<int>{5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(stop, (std::set<int>{9, 10, 11, 12}));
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
