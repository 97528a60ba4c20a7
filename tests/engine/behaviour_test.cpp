// Behaviour metrics on hand-made step logs.
#include "engine/behaviour.hpp"

#include <gtest/gtest.h>

namespace bc {
namespace {

// One step per base angle; the plant is centred from step `centred_from`
// (ground truth at the image centre), far off before.
std::vector<TrialStep> Steps(const std::vector<double>& base, int centred_from = -1) {
  std::vector<TrialStep> steps;
  for (std::size_t i = 0; i < base.size(); ++i) {
    TrialStep s;
    s.index = static_cast<int>(i);
    s.t_ms = static_cast<std::int64_t>(i) * kTickMs;
    s.joints[kBase] = base[i];
    const bool centred = centred_from >= 0 && static_cast<int>(i) >= centred_from;
    s.truth = GroundTruth{centred ? kImageCentrePx : 5.0, kImageCentrePx, 1.0, std::nullopt};
    steps.push_back(s);
  }
  return steps;
}

TEST(Behaviour, SmoothApproachHasNoOvershootAndItsPath) {
  const auto m = MeasureBehaviour(Steps({0.0, 0.1, 0.2, 0.3, 0.35, 0.35, 0.35}, 4));
  ASSERT_TRUE(m);
  ASSERT_TRUE(m->time_to_centre_s);
  EXPECT_DOUBLE_EQ(*m->time_to_centre_s, 0.4);
  EXPECT_NEAR(m->base_path_rad, 0.35, 1e-12);
  EXPECT_NEAR(m->max_base_step_rad, 0.1, 1e-12);
  EXPECT_EQ(m->base_overshoots, 0);
  EXPECT_DOUBLE_EQ(m->final_base_rad, 0.35);
}

TEST(Behaviour, OvershootAndCorrectionAreSignChangesOfTheBaseVelocity) {
  // Past the target, back, past again, settle: two changes of direction.
  const auto m = MeasureBehaviour(Steps({0.0, 0.3, 0.5, 0.4, 0.3, 0.35, 0.35}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->base_overshoots, 2);
  EXPECT_NEAR(m->base_path_rad, 0.3 + 0.2 + 0.1 + 0.1 + 0.05, 1e-12);
  EXPECT_NEAR(m->max_base_step_rad, 0.3, 1e-12);
  EXPECT_FALSE(m->time_to_centre_s);  // never centred
}

TEST(Behaviour, ServoJitterInsideTheStillBandIsNotAnOvershoot) {
  const double j = kBaseStillRadPerTick / 2;
  const auto m = MeasureBehaviour(Steps({0.0, 0.1, 0.2, 0.2 + j, 0.2, 0.2 + j, 0.3}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->base_overshoots, 0);
}

TEST(Behaviour, NoStepsNoMetricsAndNoTruthNoTimeToCentre) {
  EXPECT_FALSE(MeasureBehaviour({}));
  auto steps = Steps({0.0, 0.1}, 0);
  for (TrialStep& s : steps) s.truth.reset();  // hardware
  const auto m = MeasureBehaviour(steps);
  ASSERT_TRUE(m);
  EXPECT_FALSE(m->time_to_centre_s);
}

TEST(Behaviour, BetweenDemonstratedMapsLeftToZeroAndRightToOne) {
  EXPECT_DOUBLE_EQ(*BetweenDemonstrated(-0.4, -0.4, 0.4), 0.0);
  EXPECT_DOUBLE_EQ(*BetweenDemonstrated(0.4, -0.4, 0.4), 1.0);
  EXPECT_DOUBLE_EQ(*BetweenDemonstrated(0.0, -0.4, 0.4), 0.5);
  EXPECT_DOUBLE_EQ(*BetweenDemonstrated(0.6, -0.4, 0.4), 1.25);
  EXPECT_FALSE(BetweenDemonstrated(0.1, 0.2, 0.2));
}

}  // namespace
}  // namespace bc
