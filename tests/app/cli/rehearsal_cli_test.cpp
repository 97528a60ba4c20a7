// `--arm rehearsal` on the command line: a sweep through the simulated
// board, and every refusal one line that changes nothing.
#include <gtest/gtest.h>

#include <filesystem>

#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::testing {
namespace {

class RehearsalCli : public CliFixture {
 protected:
  RehearsalCli() : CliFixture("rehearsal-cli") {}
};

TEST_F(RehearsalCli, ASweepRunsThroughTheWireAndResumesOnlyThere) {
  const RunResult r = Bcstation(
      "experiment --arm rehearsal --baud 115200 --counts 1 --reps delta --seeds 0 --pool 3 "
      "--trials 1 --gen-trials 0 --epochs 1 --min-steps 1 --quiet --db " +
      db_);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("one arm: one cell at a time"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("experiment 1 complete"), std::string::npos) << r.out;
  {
    const db::Store store = db::Store::OpenReadOnly(db_);
    for (const DemoInfo& d : store.ListDemos()) EXPECT_EQ(d.driver, "rehearsal") << d.id;
    const std::vector<TrialInfo> trials = store.ListTrials(1);
    ASSERT_FALSE(trials.empty());
    for (const TrialInfo& t : trials) {
      EXPECT_EQ(t.driver, "rehearsal");
      EXPECT_EQ(t.clock, "wall");
    }
  }
  const RunResult card = Bcstation("report --card --db " + db_);
  EXPECT_NE(card.out.find("bcstation experiment --arm rehearsal --counts 1"), std::string::npos)
      << card.out;
  // Its pool is never reused by a simulator sweep, nor resumed in the simulator.
  const RunResult sim = Bcstation("experiment --sim --resume 1 --db " + db_);
  EXPECT_EQ(sim.code, 1) << sim.out;
  EXPECT_NE(sim.out.find("runs with --arm rehearsal"), std::string::npos) << sim.out;
  EXPECT_EQ(Lines(sim.out), 1) << sim.out;
}

TEST_F(RehearsalCli, EveryRefusalIsOneLineAndStoresNothing) {
  const std::string db = " --db " + db_;
  struct Case {
    std::string args, says;
  } cases[] = {
      {"collect --arm rehearsal --wire-fault fire@2" + db, "not a wire fault"},
      {"collect --arm rehearsal --wire-fault unplug@x" + db, "the time must be seconds"},
      {"collect --sim --wire-fault lost-reply@1" + db, "--wire-fault needs --arm rehearsal"},
      {"collect --sim --arm rehearsal" + db, "disagree"},
      {"collect --count 1" + db, "needs --sim or --arm rehearsal"},
      {"trial --model 1 --arm rehearsal --baud 4800" + db, "--baud"},
      {"hw check --arm rehearsal --port /dev/ttyUSB0", "drop --port"},
      {"hw check --wire-fault garbled@1 --port /dev/null", "--wire-fault needs --arm rehearsal"},
      {"calibrate", "give --port DEV (or --arm rehearsal)"},
      {"collect --arm rehearsal --calibration /nonexistent.json" + db, "nonexistent.json"},
  };
  for (const Case& c : cases) {
    const RunResult r = Bcstation(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_EQ(Lines(r.out), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << ": " << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(db_)) << "no refusal made a store";
}

TEST_F(RehearsalCli, AReplayOfADemoThatCannotBeReplayedIsRefusedBeforeAnyDeviceOpens) {
  ASSERT_EQ(Bcstation("collect --sim --count 1 --quiet --db " + db_).code, 0);
  for (const std::string& args :
       {std::string("demos replay 9 --db ") + db_,
        std::string("demos replay 1 --arm ssc32 --db ") + db_,
        std::string("demos replay 1 --arm ssc32 --port /nonexistent/tty --db ") + db_,
        std::string("demos replay 1 --arm sim --wire-fault garbled@1 --db ") + db_}) {
    const RunResult r = Bcstation(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_EQ(Lines(r.out), 1) << args << ": " << r.out;
  }
  EXPECT_TRUE(db::Store::OpenReadOnly(db_).ListReplays().empty()) << "no refusal stored a replay";
  const RunResult ok = Bcstation("demos replay 1 --db " + db_);
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("replay 1 of demo 1 (sim, virtual clock)"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("joint tracking"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("image difference"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("plant at the end"), std::string::npos) << ok.out;
}

}  // namespace
}  // namespace bc::testing
