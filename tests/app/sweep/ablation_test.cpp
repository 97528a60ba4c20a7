// app/sweep/ablation and `report --table ablation`: every sweep of the store
// is one arm, named by its bench and by the operator its pool's demos name,
// and each arm's cells are the ones its own Table I reports.
#include "app/sweep/ablation.hpp"

#include <gtest/gtest.h>

#include "app/services/report_data.hpp"
#include "tests/app/cli/cli_run.hpp"
#include "tests/app/sweep/experiment_fixture.hpp"

namespace bc::app {
namespace {

class AblationTest : public testing::ExperimentFixture {
 protected:
  AblationTest() : ExperimentFixture("ablation") {}
};

TEST_F(AblationTest, EverySweepIsAnArmNamedByItsBenchAndItsPoolsOperator) {
  {
    db::Store store(DbPath());
    ExperimentConfig human = Tiny();
    human.counts = {2};
    human.pool = 6;
    ExperimentConfig scripted = human;
    scripted.sim_operator = sim::SimOperator::kScripted;
    scripted.bench = sim::Bench::Randomised();
    ASSERT_TRUE(RunExperiment(store, human, std::nullopt, {}).complete);
    ASSERT_TRUE(RunExperiment(store, scripted, std::nullopt, {}).complete);
    const std::vector<reports::AblationArm> arms = LoadAblation(store);
    ASSERT_EQ(arms.size(), 2u);
    EXPECT_EQ(arms[0].bench, "bench:1");
    EXPECT_EQ(arms[0].op, "human-like");
    EXPECT_EQ(arms[1].bench, "randomised");
    EXPECT_EQ(arms[1].op, "scripted");
    for (const reports::AblationArm& a : arms) {
      const auto own = reports::BuildTable1(LoadReportData(store, a.experiment_id));
      ASSERT_EQ(a.rows.size(), own.size());
      EXPECT_EQ(a.rows[0].delta.success.successes, own[0].delta.success.successes);
      EXPECT_EQ(a.rows[0].position.success.trials, own[0].position.success.trials);
      EXPECT_EQ(a.status, "complete");
    }
  }
  const auto table = bc::testing::Bcstation("report --table ablation --db " + DbPath());
  EXPECT_EQ(table.code, 0) << table.out;
  EXPECT_NE(table.out.find("human-like"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("scripted"), std::string::npos) << table.out;
  const auto scoped =
      bc::testing::Bcstation("report --table ablation --experiment 1 --db " + DbPath());
  EXPECT_EQ(scoped.code, 1);
  EXPECT_EQ(scoped.out,
            "bcstation: --table ablation compares every sweep in the store: leave out "
            "--experiment\n");
}

TEST_F(AblationTest, AStoreWithoutASweepIsOneLine) {
  { db::Store store(DbPath()); }
  const auto r = bc::testing::Bcstation("report --table ablation --db " + DbPath());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "bcstation: " + DbPath() + " holds no sweep: run bcstation experiment --sim\n");
}

}  // namespace
}  // namespace bc::app
