// Console work forms an experiment: one model per cell, a retrain
// supersedes the cell's earlier model (kept, listed, never counted), and the
// tables, the card and `report` without --experiment all work on it.
#include "app/sweep/console_work.hpp"

#include <gtest/gtest.h>

#include "app/services/report_data.hpp"
#include "app/sweep/card.hpp"
#include "engine/trial_rules.hpp"
#include "reports/card.hpp"
#include "reports/format.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::app {
namespace {

class ConsoleWork : public bc::testing::CliFixture {
 protected:
  ConsoleWork() : CliFixture("console-work") {}

  /// Four complete sim demos, two a side.
  std::vector<std::int64_t> AddDemos(db::Store& store) {
    std::vector<std::int64_t> ids;
    for (int i = 0; i < 4; ++i) {
      DemoInfo d;
      d.offset = i % 2 ? 1.0 : -1.0;
      d.placement = PlacementLabel(d.offset);
      d.driver = "sim";
      auto w = store.BeginDemo(d);
      ids.push_back(w->id());
      d.status = DemoStatus::kComplete;
      EXPECT_TRUE(w->Finish(d).ok());
    }
    return ids;
  }

  /// A delta model of 2 demos, seed 0, of experiment `e`, `epochs` its
  /// only difference.
  static ModelRecord Model(std::int64_t e, const std::vector<std::int64_t>& demos, int epochs) {
    ModelRecord m;
    m.rep = ActionRep::kDelta;
    m.hyper.epochs = epochs;
    m.train_demo_ids = {demos[0], demos[1]};
    m.val_demo_ids = {demos[2]};
    m.test_demo_ids = {demos[3]};
    m.weights = {1.0f, 2.0f};
    m.experiment_id = e;
    return m;
  }

  /// `n` trials of `model` in experiment `e`, each `outcome`.
  static void AddTrials(db::Store& store, std::int64_t e, std::int64_t model, int n,
                        TrialOutcome outcome) {
    for (int i = 0; i < n; ++i) {
      TrialInfo t;
      t.model_id = model;
      t.experiment_id = e;
      t.offset = i % 2 ? 1.0 : -1.0;
      t.placement = PlacementLabel(t.offset);
      t.driver = "sim";
      t.seed = static_cast<std::uint64_t>(100 + i);
      auto w = store.BeginTrial(t);
      t.outcome = outcome;
      t.reason =
          outcome == TrialOutcome::kSuccess ? FailureReason::kNone : FailureReason::kNoClosure;
      t.scorer = "auto";
      t.rule = SuccessRule{};
      ASSERT_TRUE(w->Finish(t).ok());
    }
  }
};

// The defect: two models on the same 8 demos and seed shared a cell and
// Table I said 5/10. Now the retrain supersedes: only its trials count.
TEST_F(ConsoleWork, RetrainSupersedesTheCellsModelAndOnlyItsTrialsCount) {
  std::int64_t e = 0, first = 0, second = 0;
  {
    db::Store store(db_);
    const auto demos = AddDemos(store);
    e = ConsoleExperiment(store, "sim");
    EXPECT_EQ(ConsoleExperiment(store, "sim"), e);  // the same work, not a new experiment
    const db::Store::CellModel a = store.InsertCellModel(Model(e, demos, 5));
    EXPECT_FALSE(a.superseded);
    first = a.id;
    AddTrials(store, e, first, 5, TrialOutcome::kFailure);
    const db::Store::CellModel b = store.InsertCellModel(Model(e, demos, 30));
    ASSERT_TRUE(b.superseded);
    EXPECT_EQ(*b.superseded, first);
    second = b.id;
    AddTrials(store, e, second, 5, TrialOutcome::kSuccess);
  }
  db::Store store = db::Store::OpenReadOnly(db_);
  EXPECT_EQ(store.GetModel(first).superseded_by, second);  // kept, and says by what
  EXPECT_FALSE(store.GetModel(second).superseded_by);
  ASSERT_EQ(store.ListExperimentCells(e).size(), 1u);
  EXPECT_EQ(store.ListExperimentCells(e)[0].model_id, second);

  const reports::ReportData data = LoadReportData(store, e);
  ASSERT_EQ(data.models.size(), 1u);
  EXPECT_EQ(data.models[0].id, second);
  EXPECT_EQ(data.trials.size(), 5u);
  for (const TrialInfo& t : data.trials) EXPECT_EQ(t.model_id, second);
  const std::string table = reports::RenderReport(data, reports::Format::kTable);
  EXPECT_NE(table.find("5/5"), std::string::npos) << table;
  EXPECT_EQ(table.find("5/10"), std::string::npos) << table;
  // The whole store counts one model per cell as well.
  EXPECT_EQ(LoadReportData(store, std::nullopt).models.size(), 1u);
  EXPECT_EQ(DefaultReportScope(store), e);

  const reports::CardData card = LoadCardData(store, e);
  EXPECT_TRUE(card.console);
  ASSERT_EQ(card.models.size(), 1u);
  EXPECT_EQ(card.models[0].id, second);
  ASSERT_EQ(card.superseded.size(), 1u);
  EXPECT_NE(card.superseded[0].find("superseded by model " + std::to_string(second)),
            std::string::npos);
  EXPECT_EQ(card.superseded_trials, 5);
  EXPECT_EQ(card.trials.total, 5);
  EXPECT_EQ(card.trials.success, 5);
  EXPECT_EQ(card.pool, 4);
  // Nothing plans it: the record checks find nothing wrong with its cell
  // (these trials have no steps, so only their re-scoring is reported).
  for (const std::string& p : store.Check().problems) {
    EXPECT_NE(p.find("its steps score"), std::string::npos) << p;
  }
}

// `report --card` without --experiment takes the newest, as the tables do;
// console work cannot be resumed as a sweep.
TEST_F(ConsoleWork, ReportsWithoutAnExperimentTakeTheNewest) {
  std::int64_t e = 0;
  {
    db::Store store(db_);
    const auto demos = AddDemos(store);
    ExperimentRecord old;
    old.name = "older";
    old.config_json = "{}";
    old.status = "complete";
    store.CreateExperiment(old);
    e = ConsoleExperiment(store, "sim");
    const std::int64_t m = store.InsertCellModel(Model(e, demos, 5)).id;
    AddTrials(store, e, m, 2, TrialOutcome::kSuccess);
  }
  const bc::testing::RunResult card = bc::testing::Bcstation("report --card --db " + db_);
  ASSERT_EQ(card.code, 0) << card.out;
  EXPECT_NE(card.out.find("# Dataset card: experiment " + std::to_string(e) + " (console work)"),
            std::string::npos)
      << card.out;
  EXPECT_NE(card.out.find("done by hand at the bcstation console"), std::string::npos);
  const bc::testing::RunResult table = bc::testing::Bcstation("report --table paper --db " + db_);
  ASSERT_EQ(table.code, 0) << table.out;
  EXPECT_NE(table.out.find("2/2"), std::string::npos) << table.out;  // the console's trials
  const bc::testing::RunResult all = bc::testing::Bcstation("report --all --db " + db_);
  ASSERT_EQ(all.code, 0) << all.out;
  EXPECT_NE(all.out.find("all models and trials"), std::string::npos) << all.out;
  const bc::testing::RunResult both =
      bc::testing::Bcstation("report --all --experiment 1 --db " + db_);
  EXPECT_NE(both.code, 0);
  {
    db::Store store(db_);
    EXPECT_NE(ConsoleExperiment(store, "ssc32"), e);  // the arm's work is its own
  }
  const bc::testing::RunResult resume =
      bc::testing::Bcstation("experiment --sim --resume " + std::to_string(e) + " --db " + db_);
  EXPECT_NE(resume.code, 0);
  EXPECT_NE(resume.out.find("console's work, not a sweep"), std::string::npos) << resume.out;
  EXPECT_EQ(bc::testing::Lines(resume.out), 1) << resume.out;
}

}  // namespace
}  // namespace bc::app
