// drivers/sim/scripted_teleop: the earlier scripted expert, the other arm of
// the operator ablation, and how a stored demo names its operator.
#include "drivers/sim/scripted_teleop.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "drivers/sim/sim_operator.hpp"
#include "engine/trial_rules.hpp"
#include "tests/drivers/sim/episode.hpp"

namespace bc::sim {
namespace {

using testing::Episode;
using testing::RunOperatorEpisode;

class ScriptedPlacement : public ::testing::TestWithParam<double> {};

TEST_P(ScriptedPlacement, DemosCloseOnceCentredAndPassTheTrialRule) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Episode ep = RunOperatorEpisode(SimOperator::kScripted, GetParam(), seed);
    ASSERT_TRUE(ep.stopped) << "seed " << seed;
    EXPECT_LE(ep.steps.size(), 90u) << "seed " << seed;
    const TrialScore score = ScoreTrial(ep.steps);
    ASSERT_EQ(score.closures.size(), 1u) << "seed " << seed;
    EXPECT_EQ(score.outcome, TrialOutcome::kSuccess)
        << "seed " << seed << " reason " << ToString(score.reason);
    EXPECT_TRUE(IsCentred(*ep.steps.back().truth)) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(LeftRightAndBetween, ScriptedPlacement,
                         ::testing::Values(-1.0, 1.0, -0.5, 0.0, 0.6));

// A controller's sticks: capped at the style's top speeds and ramped, never
// past them, and only base, wrist and gripper move.
TEST(ScriptedTeleop, SticksStayWithinItsTopSpeedsOnBaseWristAndGripper) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    VirtualClock clock;
    SimWorld world(seed % 2 ? -1.0 : 1.0, seed, clock);
    ScriptedTeleop expert(world, seed);
    for (int t = 0; t < 120; ++t) {
      clock.WaitNextTick();
      TeleopCommand cmd;
      ASSERT_TRUE(expert.Poll(cmd).ok());
      EXPECT_LE(std::abs(cmd.velocity[0]), expert.style().base_max + 1e-9);
      EXPECT_LE(std::abs(cmd.velocity[3]), expert.style().wrist_max + 1e-9);
      EXPECT_EQ(cmd.velocity[1], 0.0);
      EXPECT_EQ(cmd.velocity[2], 0.0);
      EXPECT_EQ(cmd.velocity[4], 0.0);
      if (cmd.Has(kButtonStop)) break;
      testing::DriveOneTick(world, cmd);
    }
  }
}

TEST(ScriptedTeleop, SameSeedIsDeterministic) {
  const Episode a = RunOperatorEpisode(SimOperator::kScripted, -1.0, 4);
  const Episode b = RunOperatorEpisode(SimOperator::kScripted, -1.0, 4);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t t = 0; t < a.steps.size(); ++t)
    EXPECT_EQ(a.steps[t].command, b.steps[t].command);
}

// The two operators are different drivers of the same scenes: some human-like
// operators lean in with the shoulder or elbow, or start the wrong way; the
// controller never does either.
TEST(SimOperator, OnlyTheHumanLikeOperatorUsesShoulderOrElbowOrStartsTheWrongWay) {
  int human = 0, scripted = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    for (SimOperator op : {SimOperator::kHumanLike, SimOperator::kScripted}) {
      const double offset = seed % 2 ? -1.0 : 1.0;
      const Episode ep = RunOperatorEpisode(op, offset, seed);
      bool odd = false;
      for (const TrialStep& s : ep.steps) {
        odd = odd || s.command[1] != s.joints[1] || s.command[2] != s.joints[2];
      }
      // The plant on the left needs base +; a first base move the other way.
      for (const TrialStep& s : ep.steps) {
        const double v = s.command[0] - s.joints[0];
        if (std::abs(v) < 1e-6) continue;
        odd = odd || v * -offset < 0.0;
        break;
      }
      (op == SimOperator::kHumanLike ? human : scripted) += odd;
    }
  }
  EXPECT_GT(human, 0);
  EXPECT_EQ(scripted, 0);
}

TEST(SimOperator, NamesParseAndAStoredDemoNamesItsOperatorByItsNotes) {
  for (SimOperator op : {SimOperator::kHumanLike, SimOperator::kScripted}) {
    EXPECT_EQ(ParseSimOperator(SimOperatorName(op)), op);
    VirtualClock clock;
    SimWorld world(-1.0, 3, clock);
    DemoInfo d;
    d.driver = "sim";
    d.notes = MakeSimOperator(op, world, 3)->Describe();
    EXPECT_EQ(SimOperatorOfDemo(d), op) << d.notes;
  }
  EXPECT_FALSE(ParseSimOperator("robot"));
  DemoInfo legacy;
  legacy.driver = "sim";
  legacy.notes = "sim expert (reaction 2 ticks, gain 1.30/s, base 0.80 rad/s, wrist 0.60 rad/s)";
  EXPECT_EQ(SimOperatorOfDemo(legacy), SimOperator::kScripted);
  DemoInfo keyboard;
  keyboard.driver = "sim";
  keyboard.notes = "console";
  EXPECT_FALSE(SimOperatorOfDemo(keyboard));
}

}  // namespace
}  // namespace bc::sim
