// A writer killed mid-demo: every frame appended stays, the demo shows as
// cut short in Check() and in `bcstation db check`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "db/store.hpp"
#include "tests/db/store_fixture.hpp"
#include "tests/test_paths.hpp"

namespace bc::db {
namespace {

struct CommandResult {
  std::string output;
  int exit_code = -1;
};

CommandResult RunBinary(const std::string& args) {
  const std::string command = std::string(bc::testing::BinaryPath()) + " " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Child: records k frames of a demo and dies without finishing it, as a
// killed process would (no destructors, no Finish).
pid_t RecordAndDie(const std::string& path, int k) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  try {
    Store store(path);
    auto writer = store.BeginDemo(StoreTest::SampleDemo());
    for (int i = 0; i < k; ++i) {
      if (!writer->Append(StoreTest::SampleFrame(i)).ok()) _exit(2);
    }
    _exit(0);  // inside the scope: no destructor, no Finish, like a kill
  } catch (...) {
    _exit(3);
  }
  _exit(0);
}

TEST_F(StoreTest, KilledWriterKeepsFramesAndShowsAsCutShort) {
  const std::string path = PathIn("crash.db");
  constexpr int kFrames = 7;
  const pid_t child = RecordAndDie(path, kFrames);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);  // reaped: no zombie answers kill(pid, 0)
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  // The child never closed its connection: the WAL it left must be replayed.
  ASSERT_TRUE(std::filesystem::exists(path + "-wal"));

  {
    Store store(path);
    const auto demos = store.ListDemos();
    ASSERT_EQ(demos.size(), 1u);
    EXPECT_EQ(demos[0].status, DemoStatus::kRecording);
    EXPECT_EQ(demos[0].writer_pid, child);
    EXPECT_EQ(demos[0].frame_count, kFrames);
    const auto frames = store.LoadFrames(demos[0].id);
    ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
    for (int i = 0; i < kFrames; ++i) {
      EXPECT_EQ(frames[i].frame, SampleFrame(i).frame);
      EXPECT_EQ(frames[i].joints, SampleFrame(i).joints);
    }
    const CheckReport report = store.Check();
    ASSERT_EQ(report.interrupted_demos.size(), 1u);
    EXPECT_EQ(report.interrupted_demos[0].id, demos[0].id);
    EXPECT_TRUE(report.healthy);  // a cut-short demo is kept by design, not a fault of the file
  }

  const CommandResult check = RunBinary("db check --db " + path);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("cut short: demo 1 interrupted"), std::string::npos) << check.output;
  EXPECT_NE(check.output.find("7 frames kept"), std::string::npos) << check.output;
  EXPECT_NE(check.output.find("integrity_check: ok"), std::string::npos) << check.output;

  const CommandResult list = RunBinary("demos list --db " + path);
  EXPECT_EQ(list.exit_code, 0) << list.output;
  EXPECT_NE(list.output.find("interrupted"), std::string::npos) << list.output;
}

TEST_F(StoreTest, TrialLeftRunningByDeadWriterShowsAsInterrupted) {
  const std::string path = PathIn("trial.db");
  std::int64_t model = 0;
  {
    Store store(path);
    model = store.InsertModel(ModelRecord{});
  }
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      Store store(path);
      TrialInfo t;
      t.model_id = model;
      auto writer = store.BeginTrial(t);
      TrialStep s;
      if (!writer->AppendStep(s).ok()) _exit(2);
      _exit(0);  // inside the scope: no destructor, no Finish, like a kill
    } catch (...) {
      _exit(3);
    }
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_EQ(WEXITSTATUS(status), 0);
  Store store(path);
  const CheckReport report = store.Check();
  ASSERT_EQ(report.interrupted_trials.size(), 1u);
  EXPECT_EQ(report.interrupted_trials[0].step_count, 1);
  const CommandResult check = RunBinary("db check --db " + path);
  EXPECT_NE(check.output.find("cut short: trial 1 interrupted"), std::string::npos) << check.output;
}

// db check says what stopped each trial that was not judged, and that it
// is not counted (it printed "trial 4 aborted ()").
TEST_F(StoreTest, DbCheckGivesTheReasonOfAbortedAndEstoppedTrials) {
  const std::string path = PathIn("stopped.db");
  {
    Store store(path);
    const std::int64_t model = store.InsertModel(ModelRecord{});
    auto finish = [&](TrialOutcome o, FailureReason why, int steps, const std::string& fault) {
      TrialInfo t;
      t.model_id = model;
      auto writer = store.BeginTrial(t);
      for (int i = 0; i < steps; ++i) {
        TrialStep s;
        s.index = i;
        ASSERT_TRUE(writer->AppendStep(s).ok());
      }
      t.outcome = o;
      t.reason = why;
      t.step_count = steps;
      t.fault = fault;
      ASSERT_TRUE(writer->Finish(t).ok());
    };
    finish(TrialOutcome::kAborted, FailureReason::kAborted, 4, "");
    finish(TrialOutcome::kEstopped, FailureReason::kEstop, 12, "");
    finish(TrialOutcome::kFailure, FailureReason::kFault, 3, "camera: no frame for 500 ms");
  }
  const CommandResult check = RunBinary("db check --db " + path);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  for (const char* line :
       {"cut short: trial 1 aborted (by the operator after 4 steps (0.4 s)), 4 steps kept, not "
        "counted in k/n\n",
        "cut short: trial 2 estopped (emergency stop after 12 steps (1.2 s)), 12 steps kept, not "
        "counted in k/n\n",
        "cut short: trial 3 fault (camera: no frame for 500 ms), 3 steps kept\n",
        "trials: 3 (aborted 1, estopped 1, failure 1)"}) {
    EXPECT_NE(check.output.find(line), std::string::npos) << line << "\n" << check.output;
  }
}

TEST_F(StoreTest, DbCommandsOnMissingFileFailWithoutCreatingIt) {
  const std::string path = PathIn("nothing.db");
  for (const char* command : {"db check --db ", "demos list --db "}) {
    const CommandResult r = RunBinary(command + path);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.output, "bcstation: " + path + ": no such store\n");
    EXPECT_FALSE(std::filesystem::exists(path));
  }
}

TEST_F(StoreTest, DbCheckExitsNonZeroWithReasonsWhenUnhealthy) {
  const std::string path = PathIn("bad.db");
  {
    Store store(path);
    ModelRecord m;
    m.weights = {1.0f, 2.0f};
    store.InsertModel(m);
    Connection raw(path, false);
    raw.Exec("UPDATE models SET weights = zeroblob(8)");  // constant, no value to bind
  }
  const CommandResult r = RunBinary("db check --db " + path);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("problem: model 1: weights blob fails its size or checksum"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("unhealthy: 1 problem(s)"), std::string::npos) << r.output;
}

TEST_F(StoreTest, DemosListPrintsOneLinePerDemo) {
  const std::string path = PathIn("list.db");
  {
    Store store(path);
    for (int i = 0; i < 3; ++i) {
      DemoInfo d = SampleDemo();
      d.placement = i == 1 ? "left" : "right";
      auto w = store.BeginDemo(d);
      for (int f = 0; f <= i; ++f) ASSERT_TRUE(w->Append(SampleFrame(f)).ok());
      d.status = DemoStatus::kComplete;
      d.achieved_hz = 10.0;
      ASSERT_TRUE(w->Finish(d).ok());
    }
  }
  const CommandResult r = RunBinary("demos list --db " + path);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 3) << r.output;
  EXPECT_NE(r.output.find("     2  left        2 frames   10.0 Hz  complete"), std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace bc::db
