// Experiment cells are claimed in the store: concurrent runs of one
// experiment share its cells, a cell never gets a second model, and a claim
// held by a dead process is taken over.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <thread>
#include <tuple>

#include "app/services/report_data.hpp"
#include "app/sweep/experiment.hpp"
#include "tests/app/sweep/experiment_fixture.hpp"
#include "tests/test_paths.hpp"

namespace bc::app {
namespace {

class ExperimentClaims : public testing::ExperimentFixture {
 protected:
  ExperimentClaims() : ExperimentFixture("claims-test") {}
  static int PerModel() {
    const ExperimentConfig c = Tiny();
    return c.trials + static_cast<int>(c.offsets.size()) * c.gen_trials;
  }

  /// Creates the experiment (pool recorded) and stops as the first model
  /// starts training, as an interrupted run leaves it.
  std::int64_t CreateStopped() {
    db::Store store(DbPath());
    std::atomic<bool> stop{false};
    const ExperimentOutcome out = RunExperiment(
        store, Tiny(), std::nullopt,
        [&](const ExperimentProgress& p) {
          if (p.phase == "train") stop = true;
        },
        &stop);
    EXPECT_FALSE(out.complete);
    EXPECT_EQ(out.models_trained, 0);
    return out.id;
  }

  /// One model per (rep, seed, training-set size) of the experiment, and the
  /// trial count the sweep plans.
  void ExpectEachCellOnce(std::int64_t id) {
    db::Store store(DbPath());
    std::set<std::tuple<ActionRep, std::uint64_t, std::size_t>> cells;
    int models = 0;
    for (const ModelRecord& m : store.ListModels()) {
      if (m.experiment_id != id) continue;
      ++models;
      EXPECT_TRUE(cells.insert({m.rep, m.hyper.seed, m.train_demo_ids.size()}).second)
          << "second model " << m.id << " for a cell";
    }
    EXPECT_EQ(models, 4);
    EXPECT_EQ(store.ListTrials(id).size(), static_cast<std::size_t>(4 * PerModel()));
    EXPECT_EQ(store.GetExperiment(id).status, "complete");
    const reports::ReportData report = LoadReportData(store, id);
    EXPECT_EQ(report.models.size(), 4u);
    EXPECT_EQ(report.trials.size(), static_cast<std::size_t>(4 * PerModel()));
  }
};

TEST_F(ExperimentClaims, TwoConcurrentResumesShareCellsWithoutDuplicates) {
  const std::int64_t id = CreateStopped();
  ExperimentOutcome a, b;
  std::string error_a, error_b;
  auto resume = [&](ExperimentOutcome& out, std::string& error) {
    try {
      db::Store store(DbPath());  // one connection per thread
      out = RunExperiment(store, {}, id, {});
    } catch (const std::exception& e) {
      error = e.what();
    }
  };
  std::thread first([&] { resume(a, error_a); });
  std::thread second([&] { resume(b, error_b); });
  first.join();
  second.join();
  ASSERT_EQ(error_a, "");
  ASSERT_EQ(error_b, "");
  EXPECT_EQ(a.models_trained + b.models_trained, 4);
  EXPECT_EQ(a.trials_run + b.trials_run, 4 * PerModel());
  ExpectEachCellOnce(id);
}

struct RunResult {
  int code = -1;
  std::string out;
};

/// Starts every command at once, then collects their output and exit codes.
std::vector<RunResult> RunTogether(const std::vector<std::string>& args) {
  std::vector<FILE*> pipes;
  for (const std::string& a : args) {
    pipes.push_back(
        popen((std::string(bc::testing::BinaryPath()) + " " + a + " 2>&1").c_str(), "r"));
  }
  std::vector<RunResult> out;
  for (FILE* p : pipes) {
    RunResult& r = out.emplace_back();
    if (p == nullptr) continue;
    std::array<char, 4096> buf{};
    std::size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return out;
}

TEST_F(ExperimentClaims, TwoBinaryResumesAtOnceTrainEachCellOnce) {
  const std::int64_t id = CreateStopped();
  const std::string args =
      "experiment --sim --quiet --resume " + std::to_string(id) + " --db " + DbPath();
  const std::vector<RunResult> runs = RunTogether({args, args});
  for (const RunResult& r : runs) EXPECT_EQ(r.code, 0) << r.out;
  ExpectEachCellOnce(id);
}

TEST_F(ExperimentClaims, ResumeTakesOverTheCellOfADeadRun) {
  const std::int64_t id = CreateStopped();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      db::Store store(DbPath());
      auto claim = store.ClaimCell(id);
      _exit(claim != nullptr && claim->cell().number == 1 ? 0 : 2);  // dies holding cell 1
    } catch (...) {
      _exit(3);
    }
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_EQ(WEXITSTATUS(status), 0);
  {
    db::Store store(DbPath());
    ASSERT_EQ(store.Check().stale_claims.size(), 1u);
    const ExperimentOutcome out = RunExperiment(store, {}, id, {});
    EXPECT_TRUE(out.complete);
    EXPECT_EQ(out.models_trained, 4);
    EXPECT_TRUE(store.Check().stale_claims.empty());
  }
  ExpectEachCellOnce(id);
}

TEST_F(ExperimentClaims, ReportOfALegacyExperimentCountsOneModelPerCell) {
  db::Store store(DbPath());
  ExperimentRecord e;
  e.status = "running";
  const std::int64_t id = store.CreateExperiment(e);  // no cells, as schema 1 stored it
  // The old defect: two runs trained the same cell.
  std::vector<std::int64_t> models;
  for (int k = 0; k < 2; ++k) {
    ModelRecord m;
    m.experiment_id = id;
    models.push_back(store.InsertModel(m));
    TrialInfo t;
    t.model_id = models.back();
    t.experiment_id = id;
    t.seed = 42;
    t.offset = -1;
    auto writer = store.BeginTrial(t);
    t.outcome = TrialOutcome::kSuccess;
    ASSERT_TRUE(writer->Finish(t).ok());
  }
  const reports::ReportData report = LoadReportData(store, id);
  ASSERT_EQ(report.models.size(), 1u);
  EXPECT_EQ(report.models[0].id, models[0]);
  ASSERT_EQ(report.trials.size(), 1u);
  EXPECT_EQ(report.trials[0].model_id, models[0]);
}

}  // namespace
}  // namespace bc::app
