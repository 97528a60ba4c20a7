// A sweep on a cluster, end to end through the real binary: `experiment
// plan`, concurrent `experiment work` processes on their own shards, `db
// merge`, and the Slurm script's own stages; Table I must come out as a
// one-process run of the same experiment gives it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"
#include "tests/test_paths.hpp"

namespace bc::testing {
namespace {

namespace fs = std::filesystem;

// Counts {2, 4} x {delta, position}: four cells, each a few seconds.
constexpr const char* kSweep =
    "--counts 2,4 --seeds 0 --trials 2 --offsets 0.5 --gen-trials 1 --pool 12 --epochs 1 "
    "--min-steps 5";

class Cluster : public CliFixture {
 protected:
  Cluster() : CliFixture("cluster-test") {}

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  /// Plans experiment 1 in the main store.
  void Plan(const std::string& sweep = kSweep) {
    const RunResult plan = Bcstation("experiment plan --sim --quiet --db " + db_ + " " + sweep);
    ASSERT_EQ(plan.code, 0) << plan.out;
    ASSERT_NE(plan.out.find("experiment 1 planned: 4 cells"), std::string::npos) << plan.out;
  }
  /// Plans it and keeps a copy to run in one process.
  void PlanWithCopy() {
    Plan();
    fs::copy_file(db_, Path("one.db"));  // the store is closed: its WAL is checkpointed
  }

  /// Table I of the copy after a one-process run of experiment 1.
  std::string OneProcessTable() {
    const RunResult run = Bcstation("experiment --sim --quiet --resume 1 --db " + Path("one.db"));
    EXPECT_EQ(run.code, 0) << run.out;
    return Table(Path("one.db"));
  }

  static std::string Table(const std::string& db) {
    const RunResult r = Bcstation("report --experiment 1 --table table1 --db " + db);
    EXPECT_EQ(r.code, 0) << r.out;
    return r.out;
  }

  std::string Work(const std::string& shard, const std::string& extra = "") {
    return "experiment work --quiet --db " + db_ + " --experiment 1 --shard " + Path(shard) + " " +
           extra;
  }

  /// Every cell of experiment 1 in the main store done with one model, and
  /// the trials the sweep plans: none twice.
  void ExpectEachCellOnce() {
    const db::Store store = db::Store::OpenReadOnly(db_);
    const auto cells = store.ListExperimentCells(1);
    ASSERT_EQ(cells.size(), 4u);
    for (const db::ExperimentCell& c : cells) {
      EXPECT_EQ(c.status, db::CellStatus::kDone) << "cell " << c.number;
      EXPECT_NE(c.source.find("\"uuid\""), std::string::npos) << c.source;
    }
    EXPECT_EQ(store.ListModels().size(), 4u);
    EXPECT_EQ(store.ListTrials(1).size(), 4u * 3u);  // 2 at left/right + 1 at 0.5
    EXPECT_EQ(store.GetExperiment(1).status, "complete");
    EXPECT_TRUE(store.Check().healthy);
  }
};

TEST_F(Cluster, ThreeConcurrentWorkersMergeToTheOneProcessTable) {
  PlanWithCopy();
  std::vector<std::thread> workers;
  std::vector<RunResult> results(3);
  for (int k = 0; k < 3; ++k) {
    workers.emplace_back([&, k] { results[k] = Bcstation(Work("s" + std::to_string(k) + ".db")); });
  }
  for (auto& t : workers) t.join();
  int done = 0;
  for (const RunResult& r : results) {
    ASSERT_EQ(r.code, 0) << r.out;
    for (int c = 1; c <= 4; ++c) {
      done += r.out.find("count " + std::string(c <= 2 ? "2 " : "4 ") +
                         (c % 2 == 1 ? "delta" : "position")) != std::string::npos;
    }
  }
  EXPECT_EQ(done, 4);  // each cell's summary printed by exactly one worker

  const std::string shards = Path("s0.db") + " " + Path("s1.db") + " " + Path("s2.db");
  const RunResult merge = Bcstation("db merge " + shards + " --into " + db_);
  ASSERT_EQ(merge.code, 0) << merge.out;
  EXPECT_NE(merge.out.find("experiment 1: 4 of 4 cells done, complete"), std::string::npos)
      << merge.out;
  ExpectEachCellOnce();
  const std::string merged = Table(db_);
  EXPECT_EQ(merged, OneProcessTable());

  // Merging again changes nothing.
  const RunResult again = Bcstation("db merge " + shards + " --into " + db_);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(again.out.find("models,"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("merged before"), std::string::npos) << again.out;
  ExpectEachCellOnce();
  EXPECT_EQ(Table(db_), merged);

  // A worker finds nothing left.
  const RunResult late = Bcstation(Work("late.db"));
  EXPECT_EQ(late.code, 0) << late.out;
  EXPECT_NE(late.out.find("every cell is done already"), std::string::npos) << late.out;
}

TEST_F(Cluster, KilledWorkersCellIsTakenOverAndFinishedOnce) {
  // Training long enough (about a second) that the kill lands in cell 1.
  Plan(
      "--counts 2,4 --seeds 0 --trials 2 --offsets 0.5 --gen-trials 1 --pool 12 --epochs 1 "
      "--min-steps 60");
  const fs::path holder = fs::path(db_ + "-claims") / "experiment-1" / "cell-1" / "holder";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string shard = Path("killed.db");
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(bc::testing::BinaryPath(), bc::testing::BinaryPath(), "experiment", "work", "--quiet",
          "--db", db_.c_str(), "--experiment", "1", "--shard", shard.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(holder) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(fs::exists(holder)) << "the worker never claimed cell 1";
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // into its training
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_TRUE(fs::exists(holder)) << "the killed worker's claim is left behind";

  const RunResult next = Bcstation(Work("next.db"));
  ASSERT_EQ(next.code, 0) << next.out;
  EXPECT_NE(next.out.find("cells 1, 2, 3, 4 done"), std::string::npos) << next.out;
  bool taken = false;
  for (const auto& e : fs::directory_iterator(holder.parent_path().parent_path())) {
    taken |= e.path().filename().string().rfind("cell-1.taken-", 0) == 0;
  }
  EXPECT_TRUE(taken) << "cell 1 was not taken over";

  const RunResult merge =
      Bcstation("db merge " + Path("killed.db") + " " + Path("next.db") + " --into " + db_);
  ASSERT_EQ(merge.code, 0) << merge.out;
  EXPECT_NE(merge.out.find("killed.db: nothing new; cell 1 started there, not finished"),
            std::string::npos)
      << merge.out;
  ExpectEachCellOnce();  // Table I against one process: ThreeConcurrentWorkers...
}

TEST_F(Cluster, SlurmScriptStagesRunTheSweepAndMerge) {
  Plan();
  const std::string script = Path("exp1.sbatch");
  const RunResult write = Bcstation("experiment slurm --db " + db_ +
                                    " --experiment 1 --partition debug --time 30 --cpus 2 -o " +
                                    script + " --shards " + Path("shards"));
  ASSERT_EQ(write.code, 0) << write.out;
  const std::string text = Slurp(script);
  EXPECT_NE(text.find("#SBATCH --cpus-per-task=2"), std::string::npos) << text;
  EXPECT_NE(text.find("#SBATCH --partition=debug"), std::string::npos) << text;
  EXPECT_NE(text.find("--array=1-4"), std::string::npos) << text;
  EXPECT_EQ(RunShell("bash -n " + script + " 2>&1").code, 0);

  // Submitting, with an sbatch that records its arguments and prints job ids.
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  {
    std::ofstream fake(bin / "sbatch");
    fake << "#!/bin/sh\necho \"$@\" >> " << Path("sbatch.log") << "\n"
         << "n=$(wc -l < " << Path("sbatch.log") << "); echo $((100 + n))\n";
  }
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  const RunResult submit = RunShell("env -u SLURM_JOB_ID PATH=" + bin.string() +
                                    ":/usr/bin:/bin bash " + script + " 2>&1");
  ASSERT_EQ(submit.code, 0) << submit.out;
  EXPECT_NE(submit.out.find("cells are job 101, the merge is job 102"), std::string::npos)
      << submit.out;
  const std::string log = Slurp(Path("sbatch.log"));
  EXPECT_NE(log.find("--parsable --array=1-4 --output=" + Path("shards") + "/logs/%x-%A_%a.out " +
                     script),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("--dependency=afterany:101"), std::string::npos) << log;
  EXPECT_NE(log.find("BC_STAGE=merge"), std::string::npos) << log;

  // The array's tasks as Slurm runs them, then the merge job.
  for (int k = 1; k <= 4; ++k) {
    const RunResult task = RunShell("SLURM_JOB_ID=7 SLURM_ARRAY_TASK_ID=" + std::to_string(k) +
                                    " bash " + script + " 2>&1");
    ASSERT_EQ(task.code, 0) << task.out;
    EXPECT_NE(task.out.find("cell " + std::to_string(k) + " done"), std::string::npos) << task.out;
  }
  const RunResult merge = RunShell("SLURM_JOB_ID=8 BC_STAGE=merge bash " + script + " 2>&1");
  ASSERT_EQ(merge.code, 0) << merge.out;
  ExpectEachCellOnce();
  EXPECT_NE(merge.out.find(Table(db_)), std::string::npos)
      << merge.out;  // the merge job ends with it
}

TEST_F(Cluster, BadRequestsAreOneLineAndChangeNothing) {
  PlanWithCopy();
  const auto before = fs::file_size(db_);
  auto refused = [&](const std::string& args, const std::string& says) {
    const RunResult r = Bcstation(args);
    EXPECT_EQ(r.code, 1) << args << "\n" << r.out;
    EXPECT_EQ(Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
  };
  refused(Work("s.db", "--cell 5"), "--cell 5: experiment 1 has cells 1..4");
  refused("experiment work --db " + db_ + " --experiment 2 --shard " + Path("s.db"),
          "no experiment 2");
  refused("experiment work --db " + db_ + " --experiment 1 --shard " + db_, "is the main store");
  EXPECT_FALSE(fs::exists(Path("s.db")));

  // Shards of other stores: another experiment's settings, another pool.
  const std::string other = Path("other.db");
  ASSERT_EQ(
      Bcstation("experiment plan --sim --quiet --db " + other + " " + kSweep + " --pool-seed 9")
          .code,
      0);
  ASSERT_EQ(Bcstation("experiment work --quiet --db " + other +
                      " --experiment 1 --cell 1 --shard " + Path("other-shard.db"))
                .code,
            0);
  refused(Work("other-shard.db"), "a shard of experiment 1 of another store");
  refused("db merge " + Path("other-shard.db") + " --into " + db_,
          "a shard of another experiment 1 (its settings or pool differ");
  refused("db merge " + Path("one.db") + " --into " + db_, "not a shard");
  refused("db merge " + db_ + " --into " + db_, "is the main store itself");
  refused("experiment slurm --db " + db_ + " --experiment 1 --time soon", "--time soon");

  const std::string twin = Path("twin.db");  // planned alike, recorded apart: another pool
  ASSERT_EQ(Bcstation("experiment plan --sim --quiet --db " + twin + " " + kSweep).code, 0);
  ASSERT_EQ(Bcstation("experiment work --quiet --db " + twin + " --experiment 1 --cell 1 --shard " +
                      Path("twin-shard.db"))
                .code,
            0);
  refused("db merge " + Path("twin-shard.db") + " --into " + db_, "made from another pool");

  EXPECT_EQ(fs::file_size(db_), before);
  const db::Store store = db::Store::OpenReadOnly(db_);
  EXPECT_TRUE(store.ListModels().empty());
  for (const db::ExperimentCell& c : store.ListExperimentCells(1)) {
    EXPECT_EQ(c.status, db::CellStatus::kPending);
  }
}

}  // namespace
}  // namespace bc::testing
