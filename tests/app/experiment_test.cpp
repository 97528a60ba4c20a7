#include "app/experiment.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "app/cli.hpp"
#include "app/services.hpp"
#include "tests/app/experiment_fixture.hpp"

namespace bc::app {
namespace {

class ExperimentTest : public testing::ExperimentFixture {
 protected:
  ExperimentTest() : ExperimentFixture("exp-test") {}
};

TEST_F(ExperimentTest, QuickSweepStoresOneModelPerCellAndAllTrials) {
  db::Store store(DbPath());
  const ExperimentConfig c = Tiny();
  const ExperimentOutcome out = RunExperiment(store, c, std::nullopt, {});
  ASSERT_TRUE(out.complete);
  EXPECT_EQ(out.models_trained, 4);  // counts {2,4} x {delta, position}
  const int per_model = c.trials + static_cast<int>(c.offsets.size()) * c.gen_trials;
  EXPECT_EQ(out.trials_run, 4 * per_model);
  EXPECT_EQ(store.ListTrials(out.id).size(), static_cast<std::size_t>(4 * per_model));
  const ExperimentRecord rec = store.GetExperiment(out.id);
  EXPECT_EQ(rec.status, "complete");
  const ExperimentConfig stored = ExperimentConfig::FromJson(rec.config_json);
  EXPECT_EQ(static_cast<int>(stored.demo_ids.size()), c.pool);
  // The 4-demo training sets contain the 2-demo ones (nested), val/test fixed.
  std::vector<ModelRecord> models = store.ListModels();
  ASSERT_EQ(models.size(), 4u);
  for (const ModelRecord& m : models) {
    EXPECT_EQ(m.experiment_id, out.id);
    EXPECT_EQ(m.test_demo_ids, models[0].test_demo_ids);
    EXPECT_EQ(m.val_demo_ids, models[0].val_demo_ids);
  }
  const auto& two = models[0].train_demo_ids;
  const auto& four = models[2].train_demo_ids;
  ASSERT_EQ(two.size(), 2u);
  ASSERT_EQ(four.size(), 4u);
  EXPECT_TRUE(std::equal(two.begin(), two.end(), four.begin()));
  // Every trial is scored automatically with a reason when it failed.
  for (const TrialInfo& t : store.ListTrials(out.id)) {
    EXPECT_EQ(t.scorer, "auto");
    EXPECT_EQ(t.step_count, 100);
    EXPECT_NE(t.outcome, TrialOutcome::kRunning);
    EXPECT_EQ(t.outcome == TrialOutcome::kSuccess, t.reason == FailureReason::kNone);
  }
}

TEST_F(ExperimentTest, ResumeNeverRedoesFinishedCells) {
  db::Store store(DbPath());
  std::atomic<bool> stop{false};
  // Stop during the second cell's trials.
  const ExperimentOutcome first = RunExperiment(
      store, Tiny(), std::nullopt,
      [&](const ExperimentProgress& p) {
        if (p.cell == 2 && p.phase == "trials" && p.trial == 2) stop = true;
      },
      &stop);
  ASSERT_FALSE(first.complete);
  EXPECT_EQ(first.models_trained, 2);
  EXPECT_EQ(store.GetExperiment(first.id).status, "running");
  const std::size_t trials_before = store.ListTrials(first.id).size();
  const std::size_t models_before = store.ListModels().size();

  const ExperimentOutcome second = RunExperiment(store, {}, first.id, {});
  ASSERT_TRUE(second.complete);
  EXPECT_EQ(second.id, first.id);
  EXPECT_EQ(second.models_trained, 2);  // only cells 3 and 4
  EXPECT_EQ(store.ListModels().size(), models_before + 2);
  const ExperimentConfig c = Tiny();
  const int per_model = c.trials + static_cast<int>(c.offsets.size()) * c.gen_trials;
  // Counted trials: exactly one per model and planned scene.
  const auto counted = CountedTrials(store.ListTrials(first.id));
  EXPECT_EQ(counted.size(), static_cast<std::size_t>(4 * per_model));
  EXPECT_EQ(store.ListTrials(first.id).size(), static_cast<std::size_t>(4 * per_model));
  EXPECT_EQ(second.trials_run, 4 * per_model - static_cast<int>(trials_before));
  EXPECT_EQ(store.GetExperiment(first.id).status, "complete");
}

TEST_F(ExperimentTest, RejectsPoolTooSmallForLargestCount) {
  ExperimentConfig c = Tiny();
  c.counts = {2, 64};
  c.pool = 20;
  EXPECT_THROW(c.Validate(), CliError);
  db::Store store(DbPath());
  EXPECT_THROW(RunExperiment(store, c, std::nullopt, {}), CliError);
  EXPECT_TRUE(store.ListDemos().empty());  // nothing recorded for a bad config
  EXPECT_TRUE(store.ListExperiments().empty());
}

TEST(CountedTrials, NewestFinishedTrialPerSceneSupersedesInterruptedOne) {
  TrialInfo aborted;
  aborted.id = 1;
  aborted.model_id = 7;
  aborted.seed = 42;
  aborted.offset = -1;
  aborted.outcome = TrialOutcome::kAborted;
  aborted.reason = FailureReason::kAborted;
  TrialInfo redone = aborted;
  redone.id = 5;
  redone.outcome = TrialOutcome::kSuccess;
  redone.reason = FailureReason::kNone;
  TrialInfo other = aborted;
  other.id = 3;
  other.seed = 43;
  const auto counted = CountedTrials({aborted, other, redone});
  ASSERT_EQ(counted.size(), 2u);
  EXPECT_EQ(counted[0].id, 3);  // never redone: kept, reported as not counted
  EXPECT_EQ(counted[1].id, 5);
}

// A scored trial is not superseded by a later stopped one of the same scene.
TEST(CountedTrials, ScoredTrialWinsOverALaterStoppedOne) {
  TrialInfo scored;
  scored.id = 2;
  scored.model_id = 7;
  scored.seed = 42;
  scored.offset = 1;
  scored.outcome = TrialOutcome::kFailure;
  scored.reason = FailureReason::kNoClosure;
  TrialInfo stopped = scored;
  stopped.id = 9;
  stopped.outcome = TrialOutcome::kEstopped;
  stopped.reason = FailureReason::kEstop;
  TrialInfo running = scored;
  running.id = 11;
  running.outcome = TrialOutcome::kRunning;
  const auto counted = CountedTrials({scored, stopped, running});
  ASSERT_EQ(counted.size(), 1u);
  EXPECT_EQ(counted[0].id, 2);
}

}  // namespace
}  // namespace bc::app
