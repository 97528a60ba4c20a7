// What a path, a flag or a second worker must never do to a sweep on a
// cluster: run code through the Slurm script, break `sbatch FILE`, share a
// shard, meet a half-made shard, or leave an experiment `running` after a
// fault. Through the real binary, except where a seam is named.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/sweep/work.hpp"
#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::testing {
namespace {

namespace fs = std::filesystem;

// Counts {2, 4} x {delta, position}: four cells, each a few seconds.
constexpr const char* kSweep =
    "--counts 2,4 --seeds 0 --trials 2 --offsets 0.5 --gen-trials 1 --pool 12 --epochs 1 "
    "--min-steps 5";

/// Every shell metacharacter, quotes, a backslash, sbatch's `%` and spaces in
/// one folder name; two commands in it would make PWNED if the shell ran them.
const std::string kHostile =
    "m $(touch PWNED) `touch PWNED`;touch PWNED&|<>*?[x]{a,b}~#!\\'\"%A%x^=+@ end";

class ClusterDoors : public CliFixture {
 protected:
  ClusterDoors() : CliFixture("cluster-doors") {}

  /// Plans experiment 1 in `db`.
  static void Plan(const std::string& db) {
    ::setenv("BC_T_DB", db.c_str(), 1);
    const RunResult plan =
        Bcstation("experiment plan --sim --quiet --db \"$BC_T_DB\" " + std::string(kSweep));
    ASSERT_EQ(plan.code, 0) << plan.out;
  }

  /// An sbatch on PATH that writes each argument on its own line to
  /// sbatch.log and answers job ids 101, 102, ...
  std::string FakeSbatchPath() {
    const fs::path bin = dir_ / "bin";
    fs::create_directories(bin);
    std::ofstream fake(bin / "sbatch");
    fake << "#!/bin/sh\nprintf '%s\\n' \"$@\" ---- >> " << (dir_ / "sbatch.log").string() << "\n"
         << "n=$(grep -c -- ---- " << (dir_ / "sbatch.log").string() << "); echo $((100 + n))\n";
    fake.close();
    fs::permissions(bin / "sbatch", fs::perms::owner_all);
    return bin.string();
  }

  /// True when a file named PWNED exists anywhere under the test's folder.
  bool Pwned() const {
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      if (e.path().filename() == "PWNED") return true;
    }
    return false;
  }
};

TEST_F(ClusterDoors, SlurmScriptCarriesEveryShellMetacharacterAsData) {
  const fs::path folder = dir_ / kHostile;
  fs::create_directories(folder);
  const std::string db = (folder / "main.db").string();
  Plan(db);
  const std::string script = (folder / "job.sbatch").string();
  ::setenv("BC_T_SCRIPT", script.c_str(), 1);
  const RunResult write =
      Bcstation("experiment slurm --db \"$BC_T_DB\" --experiment 1 -o \"$BC_T_SCRIPT\"");
  ASSERT_EQ(write.code, 0) << write.out;
  EXPECT_EQ(RunShell("bash -n \"$BC_T_SCRIPT\" 2>&1").code, 0);
  const std::string text = Slurp(script);
  for (std::size_t at = 0; (at = text.find("#SBATCH", at)) != std::string::npos; ++at) {
    const std::string line = text.substr(at, text.find('\n', at) - at);
    EXPECT_EQ(line.find(dir_.string()), std::string::npos) << "a path on " << line;
  }

  // Submitting with the command it printed: every path reaches sbatch as
  // one argument, as it is.
  const std::string said = "submit with: ";
  const std::size_t at = write.out.find(said);
  ASSERT_NE(at, std::string::npos) << write.out;
  {
    std::ofstream typed(dir_ / "typed.sh");
    typed << write.out.substr(at + said.size());
  }
  const std::string bin = FakeSbatchPath();
  const RunResult submit =
      RunShell("cd \"$(dirname \"$BC_T_SCRIPT\")\" && env -u SLURM_JOB_ID PATH=" + bin +
               ":/usr/bin:/bin bash " + (dir_ / "typed.sh").string() + " 2>&1");
  ASSERT_EQ(submit.code, 0) << submit.out;
  EXPECT_NE(submit.out.find("cells are job 101, the merge is job 102"), std::string::npos)
      << submit.out;
  const std::string log = Slurp(dir_ / "sbatch.log");
  const std::string shards = (folder / "main-exp1-shards").string();
  std::string escaped;  // sbatch's filename patterns: a folder's '%' is written '%%'
  for (char c : shards) escaped += c == '%' ? std::string("%%") : std::string(1, c);
  EXPECT_NE(log.find("\n--output=" + escaped + "/logs/%x-%A_%a.out\n" + script + "\n----\n"),
            std::string::npos)
      << log;
  EXPECT_TRUE(fs::is_directory(shards + "/logs"));

  // The array's first task and the merge job, as Slurm runs them.
  const RunResult task =
      RunShell("SLURM_JOB_ID=7 SLURM_ARRAY_TASK_ID=1 bash \"$BC_T_SCRIPT\" 2>&1");
  ASSERT_EQ(task.code, 0) << task.out;
  EXPECT_TRUE(fs::exists(shards + "/cell-1.db")) << task.out;
  const RunResult merge = RunShell("SLURM_JOB_ID=8 BC_STAGE=merge bash \"$BC_T_SCRIPT\" 2>&1");
  ASSERT_EQ(merge.code, 0) << merge.out;
  EXPECT_NE(merge.out.find("cell 1 merged"), std::string::npos) << merge.out;
  EXPECT_FALSE(Pwned());
}

TEST_F(ClusterDoors, SlurmRefusesPathsItCannotCarryAndWritesNothing) {
  Plan(db_);
  const fs::path bad = dir_ / "x\ntouch PWNED\n#";
  fs::create_directories(bad);
  const std::string copy = (bad / "main.db").string();
  fs::copy_file(db_, copy);
  auto refused = [&](const std::string& args, const std::string& says) {
    const RunResult r = Bcstation(args);
    EXPECT_EQ(r.code, 1) << args << "\n" << r.out;
    EXPECT_EQ(Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
  };
  ::setenv("BC_T_BAD", copy.c_str(), 1);
  ::setenv("BC_T_SHARDS", (dir_ / "x\ntouch PWNED\n#").c_str(), 1);
  ::setenv("BC_T_TAB", (dir_ / "tab\there").c_str(), 1);
  const std::string out = " -o " + (dir_ / "job.sbatch").string();
  refused("experiment slurm --db \"$BC_T_BAD\" --experiment 1" + out,
          "--db: the path holds a newline");
  refused("experiment slurm --db " + db_ + " --experiment 1 --shards \"$BC_T_SHARDS\"" + out,
          "--shards: the path holds a newline");
  refused("experiment slurm --db " + db_ + " --experiment 1 --shards \"$BC_T_TAB\"" + out,
          "--shards: the path holds a control character");
  EXPECT_FALSE(fs::exists(dir_ / "job.sbatch"));
  EXPECT_FALSE(Pwned());
}

TEST_F(ClusterDoors, SbatchOfTheScriptItselfSubmitsTheArrayAndTheMerge) {
  Plan(db_);
  const std::string script = (dir_ / "exp1.sbatch").string();
  ASSERT_EQ(Bcstation("experiment slurm --db " + db_ + " --experiment 1 -o " + script).code, 0);
  // `sbatch FILE`: a job of its own, neither an array task nor the merge.
  const std::string bin = FakeSbatchPath();
  const RunResult job =
      RunShell("SLURM_JOB_ID=5 PATH=" + bin + ":/usr/bin:/bin bash " + script + " 2>&1");
  ASSERT_EQ(job.code, 0) << job.out;
  EXPECT_NE(job.out.find("cells are job 101, the merge is job 102"), std::string::npos) << job.out;
  const std::string log = Slurp(dir_ / "sbatch.log");
  EXPECT_NE(log.find("--array=1-4\n"), std::string::npos) << log;
  EXPECT_NE(log.find("--dependency=afterany:101\n"), std::string::npos) << log;

  // Where sbatch cannot be run, one line says how to submit.
  const RunResult none = RunShell("SLURM_JOB_ID=5 PATH=/nonexistent /bin/bash " + script + " 2>&1");
  EXPECT_EQ(none.code, 2) << none.out;
  EXPECT_EQ(Lines(none.out), 1) << none.out;
  EXPECT_NE(none.out.find("sbatch is not on PATH here: run 'bash "), std::string::npos) << none.out;
}

TEST_F(ClusterDoors, AShardAppearsWholeOrNotAtAll) {
  Plan(db_);
  const db::Store main = db::Store::OpenReadOnly(db_);
  const std::string shard = (dir_ / "cell-1.db").string();
  db::ShardInfo info;
  info.uuid = "first";
  info.experiment_id = 1;
  info.main_path = db_;
  info.host = db::HostName();
  info.pid = ::getpid();
  const std::vector<std::int64_t> pool = [&] {
    std::vector<std::int64_t> ids;
    for (const DemoInfo& d : main.ListDemos()) ids.push_back(d.id);
    return ids;
  }();
  bool filled = false;
  EXPECT_TRUE(app::MakeShard(main, shard, info, pool, [&] {
    filled = true;
    EXPECT_FALSE(fs::exists(shard)) << "the shard is visible before it is whole";
  }));
  EXPECT_TRUE(filled);
  info.uuid = "second";
  EXPECT_FALSE(app::MakeShard(main, shard, info, pool));  // the first one's stays
  EXPECT_EQ(db::Store::OpenReadOnly(shard).GetShardInfo()->uuid, "first");
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".making-"), std::string::npos) << e.path();
  }
}

TEST_F(ClusterDoors, ASecondWorkerOnOneShardIsToldItIsInUse) {
  Plan(db_);
  const std::string shard = (dir_ / "shared.db").string();
  const std::string work =
      "experiment work --quiet --db " + db_ + " --experiment 1 --shard " + shard;
  ASSERT_EQ(Bcstation(work + " --cell 1").code, 0);
  // A live worker (this process) holds cell 2 in that shard.
  db::Store held(shard);
  const auto claim = held.ClaimCell(1, 2);
  ASSERT_TRUE(claim);
  const RunResult second = Bcstation(work);
  EXPECT_EQ(second.code, 1) << second.out;
  EXPECT_EQ(Lines(second.out), 1) << second.out;
  EXPECT_NE(second.out.find("in use by pid " + std::to_string(::getpid())), std::string::npos)
      << second.out;
  EXPECT_NE(second.out.find("every worker needs its own shard"), std::string::npos) << second.out;
}

TEST_F(ClusterDoors, AClaimsHolderFileIsReadAsASharedDiskFileIs) {
  Plan(db_);
  const fs::path claims = dir_ / "claims";
  fs::create_directories(claims / "cell-1");
  fs::create_directories(claims / "cell-2");
  ASSERT_EQ(::mkfifo((claims / "cell-1" / "holder").c_str(), 0600), 0);  // once hung the worker
  {
    std::ofstream h(claims / "cell-2" / "holder");
    h << R"({"token":"t","host":"\u001b[2Jnode","shard":"s\u0007","pid":1,"claimed_ms":)"
      << R"(1,"heartbeat_ms":9000000000000})";
  }
  const std::string work = "experiment work --quiet --db " + db_ + " --experiment 1 --claims " +
                           claims.string() + " --shard " + (dir_ / "w.db").string();
  const RunResult one = Bcstation(work + " --cell 1");
  EXPECT_EQ(one.code, 1) << one.out;
  EXPECT_NE(one.out.find("--cell 1: held by a worker that is starting"), std::string::npos)
      << one.out;
  const RunResult two = Bcstation(work + " --cell 2");
  EXPECT_EQ(two.code, 1) << two.out;
  EXPECT_EQ(two.out.find('\x1b'), std::string::npos) << two.out;
  EXPECT_EQ(two.out.find('\a'), std::string::npos) << two.out;
  EXPECT_NE(two.out.find("on \\x1b[2Jnode (shard s\\x07)"), std::string::npos) << two.out;
}

TEST_F(ClusterDoors, AFaultMidSweepLeavesTheExperimentStoppedNotRunning) {
  Plan(db_);
  {
    db::Connection c(db_, false);  // a store that stops taking trials, as a full disk would
    c.Exec(
        "CREATE TRIGGER full BEFORE INSERT ON trials BEGIN SELECT RAISE(ABORT, 'disk full'); "
        "END");
  }
  const RunResult run = Bcstation("experiment --sim --quiet --resume 1 --jobs 1 --db " + db_);
  EXPECT_EQ(run.code, 1) << run.out;
  const ExperimentRecord e = db::Store::OpenReadOnly(db_).GetExperiment(1);
  EXPECT_EQ(e.status, "stopped");
  EXPECT_NE(e.notes.find("stopped by a fault: "), std::string::npos) << e.notes;
  EXPECT_NE(e.notes.find("disk full"), std::string::npos) << e.notes;
  {
    db::Connection c(db_, false);
    c.Exec("DROP TRIGGER full");
  }
  ASSERT_EQ(Bcstation("experiment --sim --quiet --resume 1 --db " + db_).code, 0);
  EXPECT_EQ(db::Store::OpenReadOnly(db_).GetExperiment(1).status, "complete");
}

TEST_F(ClusterDoors, ASweepsWholeSizeIsCappedBeforeAnythingIsStored) {
  auto refused = [&](const std::string& args, const std::string& says) {
    const RunResult r = Bcstation("experiment plan --sim --quiet --db " + db_ + " " + args);
    EXPECT_EQ(r.code, 1) << args << "\n" << r.out;
    EXPECT_EQ(Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
  };
  std::string seeds;
  for (int s = 0; s < 84; ++s) seeds += (s ? "," : "") + std::to_string(s);
  refused("--seeds " + seeds, "1008 cells; a sweep holds at most 1000");
  refused("--seeds " + seeds.substr(0, seeds.find(",26,")) + " --counts 2 --trials 1000",
          "104416 trials in 52 cells; a sweep runs at most 100000");
  EXPECT_FALSE(fs::exists(db_));
}

TEST_F(ClusterDoors, EveryRefusedFlagExitsOneAsTheStationsOwnRefusalsDo) {
  for (const char* args : {"train --rep banana --demos 2", "collect --sim --count", "--nonsense",
                           "experiment plan --sim --counts x"}) {
    const RunResult r = Bcstation(std::string(args) + " --db " + db_);
    EXPECT_EQ(r.code, 1) << args << "\n" << r.out;
  }
  EXPECT_EQ(Bcstation("--help").code, 0);
  EXPECT_EQ(Bcstation("train --help").code, 0);
  EXPECT_FALSE(fs::exists(db_));
}

}  // namespace
}  // namespace bc::testing
