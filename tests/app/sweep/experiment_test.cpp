#include "app/sweep/experiment.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/services/recording.hpp"
#include "app/services/report_data.hpp"
#include "tests/app/cli/cli_run.hpp"
#include "tests/app/sweep/experiment_fixture.hpp"

namespace bc::app {
namespace {

class ExperimentTest : public testing::ExperimentFixture {
 protected:
  ExperimentTest() : ExperimentFixture("exp-test") {}

  /// One cell (2 demos, delta) on a pool of 6 demos on `bench`, 3 trials.
  static ExperimentConfig OneCell(const std::string& bench) {
    ExperimentConfig c = Tiny();
    c.counts = {2};
    c.reps = {ActionRep::kDelta};
    c.pool = 6;
    c.bench = ParseBench(bench);
    return c;
  }
};

TEST_F(ExperimentTest, DefaultsAreBench1And20TrialsAtTheDemonstratedPlacements) {
  const ExperimentConfig c;
  EXPECT_EQ(c.bench.Id(), "bench:1");
  EXPECT_EQ(c.trials, 20);
  EXPECT_LT(ExperimentConfig::Quick().trials, c.trials);  // --quick keeps its few trials
}

// The bench is stored with the config; one stored before benches were chosen
// ran on the randomised scenes; a bad bench is refused naming the flag.
TEST_F(ExperimentTest, ConfigJsonRoundTripsTheBenchAndALegacyConfigIsRandomised) {
  ExperimentConfig c = Tiny();
  c.bench = ParseBench("bench:7");
  c.demo_ids = {1, 2, 3};
  EXPECT_EQ(ExperimentConfig::FromJson(c.ToJson()).bench.Id(), "bench:7");
  c.bench = ParseBench("randomised");
  EXPECT_EQ(ExperimentConfig::FromJson(c.ToJson()).bench.Id(), "randomised");

  nlohmann::json legacy = nlohmann::json::parse(Tiny().ToJson());
  legacy.erase("bench");
  const ExperimentConfig old = ExperimentConfig::FromJson(legacy.dump());
  EXPECT_EQ(old.bench.Id(), "randomised");
  EXPECT_EQ(old.trials, Tiny().trials);

  try {
    c.bench = ParseBench("bench:x");
    ADD_FAILURE() << "bench:x accepted";
  } catch (const CliError& e) {
    EXPECT_NE(std::string(e.what()).find("--bench 'bench:x'"), std::string::npos) << e.what();
  }
  legacy["bench"] = "nowhere";
  EXPECT_THROW(ExperimentConfig::FromJson(legacy.dump()), CliError);
}

// A pool never mixes benches: demos of another bench are left alone, the
// missing ones are recorded on the experiment's bench, and every trial runs
// on it and stores it.
TEST_F(ExperimentTest, PoolReusesOnlyDemosOfItsBenchAndTrialsStoreIt) {
  db::Store store(DbPath());
  const auto randomised = CollectSimDemos(store, 4, PlacementPlan::Alternate(), 5, {}, nullptr,
                                          sim::Bench::Randomised());
  const auto on_two = CollectSimDemos(store, 2, PlacementPlan::Alternate(), 6, {}, nullptr,
                                      sim::Bench::FromSeed(2));
  std::set<std::int64_t> other;
  for (const DemoInfo& d : randomised) other.insert(d.id);
  std::set<std::int64_t> reusable;
  for (const DemoInfo& d : on_two) {
    if (d.status == DemoStatus::kComplete) reusable.insert(d.id);
  }

  const ExperimentOutcome out = RunExperiment(store, OneCell("2"), std::nullopt, {});
  ASSERT_TRUE(out.complete);
  const ExperimentConfig stored =
      ExperimentConfig::FromJson(store.GetExperiment(out.id).config_json);
  EXPECT_EQ(stored.bench.Id(), "bench:2");  // "2" is stored as its id
  ASSERT_EQ(stored.demo_ids.size(), 6u);
  int reused = 0;
  for (const std::int64_t id : stored.demo_ids) {
    EXPECT_EQ(other.count(id), 0u) << "demo " << id << " of another bench in the pool";
    EXPECT_EQ(store.GetDemo(id).bench, "bench:2");
    reused += static_cast<int>(reusable.count(id));
  }
  EXPECT_EQ(reused, static_cast<int>(reusable.size()));
  const std::vector<TrialInfo> trials = store.ListTrials(out.id);
  ASSERT_FALSE(trials.empty());
  for (const TrialInfo& t : trials) EXPECT_EQ(t.bench, "bench:2");
}

// The operator is stored with the config (a sweep stored before it was
// chosen recorded with the human-like one), and a pool never mixes
// operators: the scripted expert's demos on the same bench are left alone by
// a human-like sweep, and a scripted sweep records and stores its own.
TEST_F(ExperimentTest, PoolReusesOnlyDemosOfItsOperatorAndTheConfigStoresIt) {
  ExperimentConfig c = OneCell("bench:2");
  c.sim_operator = sim::SimOperator::kScripted;
  EXPECT_EQ(ExperimentConfig::FromJson(c.ToJson()).sim_operator, sim::SimOperator::kScripted);
  nlohmann::json legacy = nlohmann::json::parse(c.ToJson());
  legacy.erase("operator");
  EXPECT_EQ(ExperimentConfig::FromJson(legacy.dump()).sim_operator, sim::SimOperator::kHumanLike);
  legacy["operator"] = "robot";
  EXPECT_THROW(ExperimentConfig::FromJson(legacy.dump()), CliError);

  db::Store store(DbPath());
  const auto scripted = CollectSimDemos(store, 6, PlacementPlan::Alternate(), 5, {}, nullptr,
                                        sim::Bench::FromSeed(2), 0, sim::SimOperator::kScripted);
  std::set<std::int64_t> scripted_ids;
  for (const DemoInfo& d : scripted) {
    EXPECT_EQ(d.source, kSourceSimScripted);
    scripted_ids.insert(d.id);
  }
  const ExperimentOutcome human = RunExperiment(store, OneCell("bench:2"), std::nullopt, {});
  ASSERT_TRUE(human.complete);
  for (const std::int64_t id :
       ExperimentConfig::FromJson(store.GetExperiment(human.id).config_json).demo_ids) {
    EXPECT_EQ(scripted_ids.count(id), 0u) << "scripted demo " << id << " in a human-like pool";
    EXPECT_EQ(sim::SimOperatorOfDemo(store.GetDemo(id)), sim::SimOperator::kHumanLike);
  }
  const ExperimentOutcome own = RunExperiment(store, c, std::nullopt, {});
  ASSERT_TRUE(own.complete);
  for (const std::int64_t id :
       ExperimentConfig::FromJson(store.GetExperiment(own.id).config_json).demo_ids) {
    EXPECT_EQ(sim::SimOperatorOfDemo(store.GetDemo(id)), sim::SimOperator::kScripted);
  }
}

// A resume on another bench than the stored one is refused with one line,
// before anything is recorded or claimed; a legacy sweep is a randomised one.
TEST_F(ExperimentTest, ResumeOnAnotherBenchIsRefusedAndChangesNothing) {
  std::int64_t id = 0;
  {
    db::Store store(DbPath());
    std::atomic<bool> stop{false};
    const ExperimentOutcome out = RunExperiment(
        store, OneCell("bench:1"), std::nullopt,
        [&](const ExperimentProgress& p) {
          EXPECT_EQ(p.bench, "bench:1");
          if (p.phase == "train") stop = true;
        },
        &stop);
    ASSERT_FALSE(out.complete);
    id = out.id;
    const ExperimentConfig stored = ExperimentConfig::FromJson(store.GetExperiment(id).config_json);
    EXPECT_THROW(RequireSameBench(stored, id, ParseBench("randomised")), CliError);
    EXPECT_NO_THROW(RequireSameBench(stored, id, ParseBench("1")));  // the same bench, spelt short
  }
  const auto count = [&] {
    const db::Store store = db::Store::OpenReadOnly(DbPath());
    int pending = 0;
    for (const db::ExperimentCell& c : store.ListExperimentCells(id)) {
      pending += c.status == db::CellStatus::kPending ? 1 : 0;
    }
    return std::make_tuple(store.ListDemos().size(), store.ListModels().size(),
                           store.ListTrials().size(), pending);
  };
  const auto before = count();
  const bc::testing::RunResult r =
      bc::testing::Bcstation("experiment --sim --quiet --resume " + std::to_string(id) +
                             " --bench randomised --db " + DbPath());
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(bc::testing::Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("--bench randomised: experiment " + std::to_string(id) +
                       " runs on bench:1; resume it on its own bench"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(count(), before);
  EXPECT_EQ(std::get<3>(before), 1);  // its one cell still pending
}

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

// Two cells at once (threads with one training thread each) give the same
// models, bit for bit, and the same trials as one at a time.
TEST_F(ExperimentTest, JobsWorkCellsAtOnceWithTheSameResults) {
  auto run = [&](const std::string& path, int jobs) {
    db::Store store(path);
    const ExperimentOutcome out = RunExperiment(store, Tiny(), std::nullopt, {}, nullptr, jobs);
    EXPECT_TRUE(out.complete);
    EXPECT_EQ(out.models_trained, 4);
    std::map<std::tuple<int, ActionRep>, std::uint64_t> weights;
    for (const ModelRecord& m : store.ListModels()) {
      const ModelRecord full = store.GetModel(m.id);
      std::uint64_t h = 1469598103934665603ull;
      for (float w : full.weights) {
        std::uint32_t bits;
        std::memcpy(&bits, &w, sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
      }
      EXPECT_TRUE(weights.insert({{static_cast<int>(m.train_demo_ids.size()), m.rep}, h}).second);
    }
    std::multiset<std::tuple<std::uint64_t, double, TrialOutcome>> trials;
    for (const TrialInfo& t : store.ListTrials(out.id))
      trials.insert({t.seed, t.offset, t.outcome});
    return std::make_pair(weights, trials);
  };
  const auto one = run(DbPath(), 1);
  const auto two = run((dir_ / "two.db").string(), 2);
  EXPECT_EQ(one.first.size(), 4u);
  EXPECT_EQ(one.first, two.first);
  EXPECT_EQ(one.second, two.second);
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
