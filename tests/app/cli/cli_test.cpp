// The binary's answers to bad input: one line naming the problem, a non-zero
// exit, and nothing changed in the store.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"
#include "tests/test_paths.hpp"

namespace {

using bc::testing::Lines;
using bc::testing::RunResult;
using bc::testing::Slurp;

RunResult Bcstation(const std::string& args) {
  return bc::testing::RunBinary(bc::testing::BinaryPath(), args);
}

class Cli : public bc::testing::CliFixture {
 protected:
  Cli() : CliFixture("cli-test") {}
};

// A seed names the same demos in any process: two separate runs of the
// binary record byte-identical frames, joints, commands and scene configs.
TEST_F(Cli, OneSeedGivesByteIdenticalDemosFromTwoProcesses) {
  const std::string a = (dir_ / "a.db").string(), b = (dir_ / "b.db").string();
  for (const std::string& db : {a, b}) {
    const RunResult r = Bcstation("collect --sim --count 3 --seed 99 --quiet --db " + db);
    ASSERT_EQ(r.code, 0) << r.out;
  }
  const bc::db::Store sa = bc::db::Store::OpenReadOnly(a), sb = bc::db::Store::OpenReadOnly(b);
  const auto da = sa.ListDemos(), db = sb.ListDemos();
  ASSERT_EQ(da.size(), 3u);
  ASSERT_EQ(db.size(), da.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].seed, db[i].seed);
    EXPECT_EQ(da[i].config, db[i].config);
    EXPECT_EQ(da[i].start_pose, db[i].start_pose);
    const auto fa = sa.LoadFrames(da[i].id), fb = sb.LoadFrames(db[i].id);
    ASSERT_EQ(fa.size(), fb.size()) << "demo " << i;
    for (std::size_t k = 0; k < fa.size(); ++k) {
      EXPECT_EQ(fa[k].frame, fb[k].frame) << "demo " << i << " frame " << k;
      EXPECT_EQ(fa[k].joints, fb[k].joints) << "demo " << i << " frame " << k;
      EXPECT_EQ(fa[k].command.velocity, fb[k].command.velocity) << "demo " << i << " frame " << k;
    }
  }
}

// Demos and trials name the bench they ran on; a trial runs on the bench of
// its model's demos unless told otherwise; a bad --bench changes nothing.
TEST_F(Cli, BenchIsStoredWithDemosAndTrialsFollowTheirModelsBench) {
  const RunResult bad = Bcstation("collect --sim --count 1 --bench bench:x --db " + db_);
  EXPECT_NE(bad.code, 0);
  EXPECT_EQ(Lines(bad.out), 1) << bad.out;
  EXPECT_NE(bad.out.find("--bench 'bench:x': use randomised or bench:SEED"), std::string::npos)
      << bad.out;
  EXPECT_FALSE(std::filesystem::exists(db_));
  ASSERT_EQ(Bcstation("collect --sim --count 10 --quiet --bench bench:3 --db " + db_).code, 0);
  ASSERT_EQ(
      Bcstation("train --rep delta --demos 8 --epochs 1 --min-steps 1 --quiet --db " + db_).code,
      0);
  ASSERT_EQ(Bcstation("trial --model 1 --sim --db " + db_).code, 0);
  ASSERT_EQ(Bcstation("trial --model 1 --sim --bench randomised --db " + db_).code, 0);
  const bc::db::Store store = bc::db::Store::OpenReadOnly(db_);
  for (const bc::DemoInfo& d : store.ListDemos()) EXPECT_EQ(d.bench, "bench:3");
  const auto trials = store.ListTrials();
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0].bench, "bench:3");
  EXPECT_EQ(trials[1].bench, "randomised");
  const auto json = store.BenchJson("bench:3");
  ASSERT_TRUE(json);
  EXPECT_NE(json->find("\"seed\":3"), std::string::npos) << *json;
  // A model of demos from two benches needs to be told which.
  ASSERT_EQ(Bcstation("collect --sim --count 10 --quiet --bench randomised --db " + db_).code, 0);
  ASSERT_EQ(
      Bcstation("train --rep delta --demos 16 --epochs 1 --min-steps 1 --quiet --db " + db_).code,
      0);
  const RunResult mixed = Bcstation("trial --model 2 --sim --db " + db_);
  EXPECT_NE(mixed.code, 0);
  EXPECT_NE(mixed.out.find("model 2's demos ran on different benches (bench:3, randomised); "
                           "choose one with --bench"),
            std::string::npos)
      << mixed.out;
  EXPECT_EQ(Bcstation("trial --model 2 --sim --bench bench:3 --db " + db_).code, 0);
}

// Demos are recorded on the fixed bench:1 unless a bench is named; the
// experiment's help names its bench and 20 trials a model by default.
TEST_F(Cli, CollectRecordsOnBench1UnlessToldOtherwise) {
  ASSERT_EQ(Bcstation("collect --sim --count 1 --quiet --db " + db_).code, 0);
  const bc::db::Store store = bc::db::Store::OpenReadOnly(db_);
  ASSERT_EQ(store.ListDemos().size(), 1u);
  EXPECT_EQ(store.ListDemos()[0].bench, "bench:1");
  EXPECT_TRUE(store.BenchJson("bench:1").has_value());
  const RunResult help = Bcstation("experiment --help");
  EXPECT_NE(help.out.find("--bench"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("(default bench:1;"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("left/right (default 20)"), std::string::npos) << help.out;
}

// The simulator's camera latency (docs/simulator.md) is a flag on collect
// and trial, stored with what it recorded; out of range is refused unstored.
TEST_F(Cli, CameraLatencyIsStoredWithTheDemoAndTheTrial) {
  const RunResult bad =
      Bcstation("collect --sim --count 1 --quiet --camera-latency 101 --db " + db_);
  EXPECT_NE(bad.code, 0);
  EXPECT_EQ(Lines(bad.out), 1) << bad.out;
  EXPECT_NE(bad.out.find("--camera-latency"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(db_));
  ASSERT_EQ(Bcstation("collect --sim --count 4 --quiet --camera-latency 100 --db " + db_).code, 0);
  ASSERT_EQ(
      Bcstation("train --rep delta --demos 2 --epochs 1 --min-steps 1 --quiet --db " + db_).code,
      0);
  ASSERT_EQ(Bcstation("trial --sim --model 1 --camera-latency 100 --db " + db_).code, 0);
  const bc::db::Store store = bc::db::Store::OpenReadOnly(db_);
  const auto config = nlohmann::json::parse(store.ListDemos()[0].config);
  EXPECT_EQ(config["camera"]["latency_ms"].get<int>(), 100);
  EXPECT_NE(store.ListTrials()[0].notes.find("camera latency 100 ms"), std::string::npos)
      << store.ListTrials()[0].notes;
}

TEST_F(Cli, MissingStoreIsOneLineErrorAndNotCreated) {
  for (const char* cmd : {"db check", "demos list", "models list", "train --rep delta --demos 2",
                          "report --format table"}) {
    const RunResult r = Bcstation(std::string(cmd) + " --db " + db_);
    EXPECT_NE(r.code, 0) << cmd;
    EXPECT_EQ(Lines(r.out), 1) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("no such store"), std::string::npos) << cmd << ": " << r.out;
    EXPECT_FALSE(std::filesystem::exists(db_)) << cmd;
  }
}

TEST_F(Cli, BadFlagsNameTheProblemAndChangeNothing) {
  ASSERT_EQ(Bcstation("collect --sim --count 4 --quiet --db " + db_).code, 0);
  // Let SQLite fold the WAL into the file so the bytes compare stably.
  ASSERT_EQ(Bcstation("db check --db " + db_).code, 0);
  const std::string before = Slurp(db_);
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {"collect --sim --count 2 --placement middle", "placement 'middle'"},
      {"collect --count 2", "needs --sim"},
      {"train --rep velocity --demos 2", "--rep 'velocity'"},
      {"train --rep delta --demos 50", "train"},
      {"trial --model 99 --sim", "no model 99"},
      {"report --format pdf", "--format 'pdf'"},
      {"demos show 77", "no demo 77"},
      {"experiment --sim --counts 2,64 --pool 20", "--pool 20"},
  };
  for (const Case& c : cases) {
    const RunResult r = Bcstation(c.args + " --db " + db_);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_EQ(Lines(r.out), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << ": " << r.out;
  }
  ASSERT_EQ(Bcstation("db check --db " + db_).code, 0);
  EXPECT_EQ(Slurp(db_), before);
}

TEST_F(Cli, CorruptSafetensorsImportIsRefused) {
  ASSERT_EQ(Bcstation("collect --sim --count 3 --quiet --db " + db_).code, 0);
  const auto bad = dir_ / "bad.safetensors";
  std::ofstream(bad, std::ios::binary) << "\x10\0\0\0\0\0\0\0{not json at all";
  const RunResult r = Bcstation("model import " + bad.string() + " --db " + db_);
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("bad.safetensors"), std::string::npos) << r.out;
  EXPECT_NE(Bcstation("models list --db " + db_).out.find("no models"), std::string::npos);
}

// What will run is said before it runs: --min-steps raising the epochs, and a
// budget far below the defaults' as a warning.
TEST_F(Cli, TrainSaysWhatWillRunAndWarnsOfASmallBudget) {
  ASSERT_EQ(Bcstation("collect --sim --count 5 --quiet --db " + db_).code, 0);
  const RunResult r =
      Bcstation("train --rep delta --demos 2 --epochs 1 --min-steps 20 --quiet --db " + db_);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("train: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" Adam steps (--min-steps 20 needs more than --epochs 1)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("warning: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("under a third of the defaults'"), std::string::npos) << r.out;
  EXPECT_LT(r.out.find("train: "), r.out.find("model 1:")) << r.out;  // before the result
}

TEST_F(Cli, CollectTrainTrialReportEndToEnd) {
  ASSERT_EQ(Bcstation("collect --sim --count 10 --quiet --db " + db_).code, 0);
  const RunResult train =
      Bcstation("train --rep delta --demos 2 --epochs 1 --min-steps 10 --quiet --db " + db_);
  ASSERT_EQ(train.code, 0) << train.out;
  EXPECT_NE(train.out.find("model 1: delta on 2 demos"), std::string::npos) << train.out;
  const RunResult trial = Bcstation("trial --model 1 --sim --count 2 --db " + db_);
  ASSERT_EQ(trial.code, 0) << trial.out;
  EXPECT_NE(trial.out.find("trial 2: model 1 delta  right"), std::string::npos) << trial.out;
  const auto tex = dir_ / "table.tex";
  ASSERT_EQ(
      Bcstation("report --format latex --table table1 -o " + tex.string() + " --db " + db_).code,
      0);
  const std::string latex = Slurp(tex);
  EXPECT_NE(latex.find("\\begin{tabular}{c rr c rr c}"), std::string::npos);
  EXPECT_NE(latex.find("\n2 & "), std::string::npos) << latex;
  const auto st = dir_ / "m.safetensors";
  ASSERT_EQ(Bcstation("model export 1 -o " + st.string() + " --db " + db_).code, 0);
  const RunResult imp = Bcstation("model import " + st.string() + " --db " + db_);
  ASSERT_EQ(imp.code, 0) << imp.out;
  EXPECT_NE(imp.out.find("as model 2"), std::string::npos) << imp.out;
  const RunResult pred = Bcstation("model predict 2 --demo 1 --csv --db " + db_);
  ASSERT_EQ(pred.code, 0) << pred.out;
  EXPECT_EQ(pred.out.rfind("t,true_base", 0), 0u) << pred.out;
}

}  // namespace
