// Numbers on the command line: every out-of-range or malformed value is one
// line naming the flag and its range, a non-zero exit and no change to the
// store; none is wrapped around (a negative seed) or replaced by a default.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/common/error.hpp"
#include "app/common/limits.hpp"
#include "app/sweep/experiment.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::app {
namespace {

using bc::testing::Bcstation;
using bc::testing::Lines;
using bc::testing::RunResult;
using bc::testing::Slurp;

class CliNumbers : public bc::testing::CliFixture {
 protected:
  CliNumbers() : CliFixture("cli-numbers") {}
};

struct Case {
  std::string args;
  std::vector<std::string> says;  ///< every one must appear in the one line
  bool db = true;                 ///< append --db STORE
};

TEST_F(CliNumbers, OutOfRangeValuesAreOneLineNamingFlagAndRangeAndStoreNothing) {
  ASSERT_EQ(Bcstation("collect --sim --count 2 --quiet --db " + db_).code, 0);
  ASSERT_EQ(Bcstation("db check --db " + db_).code, 0);  // folds the WAL into the file
  const std::string before = Slurp(db_);
  const std::string id_range = "[1, 9223372036854775807]";
  const std::string seed_range = "[0, 18446744073709551615]";
  const Case cases[] = {
      // experiment: nothing given is replaced by a default, --resume is an id.
      {"experiment --sim --resume -1", {"--resume", id_range}},
      {"experiment --sim --resume 0", {"--resume", id_range}},
      {"experiment --sim --trials -5", {"--trials", "[0, 1000]"}},
      {"experiment --sim --gen-trials -1", {"--gen-trials", "[0, 1000]"}},
      {"experiment --sim --epochs -2", {"--epochs", "[1, 10000]"}},
      {"experiment --sim --epochs 0", {"--epochs", "[1, 10000]"}},
      {"experiment --sim --min-steps -1", {"--min-steps", "[0, 10000000]"}},
      {"experiment --sim --pool -7", {"--pool", "[3, 1000]"}},
      {"experiment --sim --pool 5000", {"--pool", "[3, 1000]", "over 1 GB"}},
      {"experiment --sim --counts 999999", {"--counts", "[1, 800]", "1000 demos"}},
      {"experiment --sim --counts 2,0", {"--counts", "[1, 800]"}},
      {"experiment --sim --counts 2,x", {"--counts", "'x'", "[1, 800]"}},
      {"experiment --sim --seeds 0,-1", {"--seeds", seed_range}},
      {"experiment --sim --pool-seed -1", {"--pool-seed", seed_range}},
      {"experiment --sim --offsets 0.5,1.5", {"--offsets", "(-1, 1)"}},
      {"experiment --sim --offsets nan", {"--offsets", "(-1, 1)"}},
      {"experiment --sim --trials 1e3", {"--trials", "'1e3'", "[0, 1000]"}},
      {"experiment --sim --resume 1 --counts 2", {"--resume", "excludes", "--counts"}},
      {"experiment --sim --bench bench:-1", {"--bench 'bench:-1'", "bench:SEED"}},
      // collect, demos
      {"collect --sim --count 0", {"--count", "[1, 1000]"}},
      {"collect --sim --count 1000000", {"--count", "[1, 1000]"}},
      {"collect --sim --count -3", {"--count", "[1, 1000]"}},
      {"collect --sim --seed -1", {"--seed", seed_range}},
      {"collect --sim --seed 18446744073709551616", {"--seed", seed_range}},
      {"collect --sim --seed 0x10", {"--seed", seed_range}},
      {"demos show -1", {"id", id_range}},
      {"demos show 1 --every 0", {"--every", "[1, 1000]"}},
      // train, models
      {"train --rep delta --demos 0", {"--demos", "[1, 1000]"}},
      {"train --rep delta --demos 2 --seed -1", {"--seed", seed_range}},
      {"train --rep delta --demos 2 --split-seed -1", {"--split-seed", seed_range}},
      {"train --rep delta --demos 2 --epochs -2", {"--epochs", "[1, 10000]"}},
      {"train --rep delta --demos 2 --min-steps -1", {"--min-steps", "[0, 10000000]"}},
      {"model export -1 -o x.safetensors", {"id", id_range}},
      {"model predict 0 --demo 1", {"id", id_range}},
      {"model predict 1 --demo -1", {"--demo", id_range}},
      // trials, report
      {"trial --model -1 --sim", {"--model", id_range}},
      {"trial --model 1 --sim --count 0", {"--count", "[1, 1000]"}},
      {"trial --model 1 --sim --seed -1", {"--seed", seed_range}},
      {"trials show -1", {"id", id_range}},
      {"trials list --experiment -1", {"--experiment", id_range}},
      {"report --experiment -1", {"--experiment", id_range}},
      {"report --experiment 0", {"--experiment", id_range}},
      // console, bench, hardware
      {"console --seed -1", {"--seed", seed_range}},
      {"console --camera -1", {"--camera", "[0, 255]"}},
      {"console --baud 1234", {"--baud", "9600"}},
      {"bench --train-seconds 0", {"--train-seconds", "[1, 600]"}, false},
      {"bench --render-frames 5", {"--render-frames", "[100, 10000000]"}, false},
      {"bench --store-demos -1", {"--store-demos", "[1, 10000]"}, false},
      {"hw check --camera -1", {"--camera", "[0, 255]"}, false},
      {"hw check --port /dev/null --baud -1", {"--baud", "9600"}, false},
      {"calibrate --port /dev/null --baud 5", {"--baud", "9600"}, false},
  };
  for (const Case& c : cases) {
    const RunResult r = Bcstation(c.args + (c.db ? " --db " + db_ : ""));
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_EQ(Lines(r.out), 1) << c.args << ": " << r.out;
    for (const std::string& s : c.says) {
      EXPECT_NE(r.out.find(s), std::string::npos) << c.args << " should say " << s << ": " << r.out;
    }
  }
  ASSERT_EQ(Bcstation("db check --db " + db_).code, 0);
  EXPECT_EQ(Slurp(db_), before);
}

TEST_F(CliNumbers, LegitimateNegativeAndLargeValuesStillWork) {
  const RunResult offset =
      Bcstation("collect --sim --count 1 --placement -0.5 --quiet --db " + db_);
  ASSERT_EQ(offset.code, 0) << offset.out;
  const RunResult big =
      Bcstation("collect --sim --count 1 --seed 18446744073709551615 --quiet --db " + db_);
  ASSERT_EQ(big.code, 0) << big.out;
  EXPECT_NE(big.out.find("recorded 1 demos"), std::string::npos) << big.out;
  // Negative offsets pass the flag checks (the refusal is about --sim, not a number).
  const RunResult sweep = Bcstation("experiment --offsets -0.5,-0.25 --counts 2 --db " + db_);
  EXPECT_NE(sweep.code, 0);
  EXPECT_NE(sweep.out.find("needs --sim"), std::string::npos) << sweep.out;
}

TEST(ExperimentValidate, RefusesOutOfRangeSettingsFromAnySource) {
  // The same ranges hold for settings built in code or read back from a store.
  auto refused = [](ExperimentConfig c, const std::string& says) {
    try {
      c.Validate();
    } catch (const CliError& e) {
      return std::string(e.what()).find(says) != std::string::npos;
    }
    return false;
  };
  ExperimentConfig c;
  c.Validate();
  EXPECT_TRUE(refused(
      [] {
        auto x = ExperimentConfig{};
        x.trials = -5;
        return x;
      }(),
      "--trials"));
  EXPECT_TRUE(refused(
      [] {
        auto x = ExperimentConfig{};
        x.gen_trials = -1;
        return x;
      }(),
      "--gen-trials"));
  EXPECT_TRUE(refused(
      [] {
        auto x = ExperimentConfig{};
        x.epochs = 0;
        return x;
      }(),
      "--epochs"));
  EXPECT_TRUE(refused(
      [] {
        auto x = ExperimentConfig{};
        x.min_steps = -1;
        return x;
      }(),
      "--min-steps"));
  EXPECT_TRUE(refused(
      [] {
        auto x = ExperimentConfig{};
        x.counts = {999999};
        x.pool = 1249999;
        return x;
      }(),
      "--counts: 999999 is not in [1, 800]"));
  EXPECT_TRUE(refused(
      [] {
        auto x = ExperimentConfig{};
        x.pool = 1250000;
        return x;
      }(),
      "[3, 1000]"));
  EXPECT_NO_THROW(ExperimentConfig::Quick().Validate());
}

TEST(FlagChecks, IntProblemReadsOnlyPlainWholeNumbers) {
  EXPECT_EQ(IntProblem("5", 1, 10), "");
  EXPECT_EQ(IntProblem("-5", -10, 10), "");
  EXPECT_EQ(IntProblem("0", 1, 10), "0 is not in [1, 10]");
  EXPECT_EQ(IntProblem("11", 1, 10, "why"), "11 is not in [1, 10] (why)");
  EXPECT_EQ(IntProblem("99999999999999999999", 1, 10), "99999999999999999999 is not in [1, 10]");
  for (const char* bad : {"", "+5", "5x", "0x5", "1e1", " 5", "5.0"}) {
    EXPECT_NE(IntProblem(bad, 1, 10), "") << bad;
  }
}

}  // namespace
}  // namespace bc::app
