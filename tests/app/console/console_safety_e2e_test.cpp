// End to end, the console's safety at the sizes an operator uses (80x24 and
// below) in tmux: one question at a time, shown whole on the modal line and
// cancelled by a stop; below 80x24 the stop shows and only the stop and quit
// act; Ctrl-C asks like q (a second forces the quit and says what it kept);
// c asks before it cancels a training run; keys the stop refuses say so.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "db/store.hpp"
#include "tests/app/console/tmux_fixture.hpp"

namespace bc::app::console {
namespace {

namespace fs = std::filesystem;
using testing::Has;
using testing::HaveTmux;
using testing::Header;
using testing::Quit;
using testing::Slurp;
using testing::Station;
using testing::Tmux;

// Issue 22, 1: on Reports at 80x24 with "replace ...? y/n" on screen, Space
// then R once left the release question off the screen and the replace
// question open, so the first y released the stop and the second replaced
// the file. Now the stop cancels the replace question, the release question
// shows whole on the modal line, its y releases and a later y replaces nothing.
TEST(ConsoleEndToEnd, AStopCancelsAnOpenQuestionAndTheReleaseQuestionShowsWhole) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  Station station("replace");
  fs::create_directories(station.dir() / "exports");
  std::ofstream(station.dir() / "exports" / "station-table1.csv") << "my notes\n";
  Tmux tmux("replace");
  station.Open(tmux, 80, 24);
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("5");
  ASSERT_TRUE(tmux.WaitFor("export as")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("replace exports/station-table1.csv? y/n")) << tmux.last();
  tmux.Keys("Space");
  ASSERT_TRUE(tmux.WaitFor("E-STOP: held at")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("E-STOP: export cancelled: kept exports/station-table1.csv"))
      << tmux.last();
  std::string screen = tmux.Settled();
  EXPECT_FALSE(Has(screen, "replace exports/station-table1.csv?")) << screen;
  tmux.Keys("R");
  ASSERT_TRUE(tmux.WaitFor("release the E-STOP? y releases (nothing moves), else kept"))
      << tmux.last();
  EXPECT_FALSE(Has(tmux.last(), "replace exports/station-table1.csv?")) << tmux.last();
  tmux.Keys("y");
  ASSERT_TRUE(tmux.WaitFor("E-STOP released")) << tmux.last();
  EXPECT_FALSE(Has(Header(tmux.last()), "E-STOP")) << tmux.last();
  tmux.Keys("y");  // no question is open: this y answers nothing
  screen = tmux.Settled();
  EXPECT_FALSE(Has(screen, "wrote ")) << screen;
  EXPECT_EQ(Slurp(station.dir() / "exports" / "station-table1.csv"), "my notes\n");

  // Without an open question: Space, R, n shows the question, then "cancelled".
  tmux.Keys("Space");
  ASSERT_TRUE(tmux.WaitFor("E-STOP: held at")) << tmux.last();
  tmux.Keys("R");
  ASSERT_TRUE(tmux.WaitFor("release the E-STOP? y releases")) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("release cancelled: E-STOP still latched")) << tmux.last();
  EXPECT_TRUE(Has(Header(tmux.last()), "E-STOP")) << tmux.last();
  Quit(tmux);
  EXPECT_FALSE(tmux.Alive());
  EXPECT_EQ(Slurp(station.dir() / "exports" / "station-table1.csv"), "my notes\n");
}

// Issue 22, 2: below 80x24 only "terminal too small" showed, yet every key
// acted (Enter ran a series at 70x20; Space, R, y latched and released at
// 80x23 unseen). Now the stop's state shows at any size and only the stop
// and quit act.
TEST(ConsoleEndToEnd, BelowTheSmallestSizeTheStopShowsAndOnlyTheStopAndQuitAct) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  Station station("small");
  Tmux tmux("small");
  station.Open(tmux, 80, 24);
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("4");
  ASSERT_TRUE(tmux.WaitFor("< 1 delta N=1 >")) << tmux.last();
  tmux.Resize(70, 20);
  ASSERT_TRUE(tmux.WaitFor("terminal too small (need 80x24, have 70x20)")) << tmux.last();
  EXPECT_TRUE(Has(tmux.last(), "no stop latched")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("refused: terminal too small")) << tmux.last();
  tmux.Resize(80, 23);
  ASSERT_TRUE(tmux.WaitFor("have 80x23")) << tmux.last();
  tmux.Keys("Space");
  ASSERT_TRUE(tmux.WaitFor("E-STOP: held at base")) << tmux.last();
  tmux.Keys("R");
  ASSERT_TRUE(tmux.WaitFor("refused: terminal too small")) << tmux.last();
  tmux.Keys("y");
  tmux.Settled();
  tmux.Resize(80, 24);
  ASSERT_TRUE(tmux.WaitFor("Trials")) << tmux.last();
  const std::string screen = tmux.Settled();
  EXPECT_EQ(Header(screen).rfind("E-STOP: held at", 0), 0u) << screen;  // still latched
  EXPECT_FALSE(Has(screen, "RUNNING")) << screen;
  Quit(tmux);
  EXPECT_FALSE(tmux.Alive());
  db::Store store = db::Store::OpenExisting(station.db());
  EXPECT_TRUE(store.ListTrials().empty());  // nothing ran unseen
}

// Issue 22, 3: Ctrl-C quit at once, losing a training run or cutting a demo.
// Now it asks what q asks; n stays; a second Ctrl-C forces the quit and the
// terminal is told what was kept.
TEST(ConsoleEndToEnd, CtrlCAsksLikeQAndASecondCtrlCForcesTheQuitSayingWhatItKept) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  Station station("ctrlc");
  Tmux tmux("ctrlc");
  station.Open(tmux, 80, 24, "echo console-exited-\\$?; sleep 60");
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("C-c");
  ASSERT_TRUE(tmux.WaitFor("frames as cut short? y/n")) << tmux.last();
  EXPECT_FALSE(Has(tmux.last(), "console-exited")) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("quit cancelled")) << tmux.last();
  EXPECT_TRUE(Has(tmux.last(), "RECORDING")) << tmux.last();
  tmux.Keys("C-c");
  ASSERT_TRUE(tmux.WaitFor("frames as cut short? y/n")) << tmux.last();
  tmux.Keys("C-c");
  ASSERT_TRUE(tmux.WaitFor("console-exited-130")) << tmux.last();
  EXPECT_TRUE(Has(tmux.last(), "bcstation: quit (forced by Ctrl-C): the demo was kept as cut short")) << tmux.last();
  db::Store store = db::Store::OpenExisting(station.db());
  const auto demos = store.ListDemos();
  ASSERT_EQ(demos.size(), 4u);
  EXPECT_EQ(demos.back().status, DemoStatus::kCutShort);
}

// Issue 22, 4: c cancelled a training run without asking; under a stop the
// key line and ? drew refused keys as available, and a said "no trial
// running". Now c asks, and the stop's refusals say the stop.
TEST(ConsoleEndToEnd, CancelAsksFirstAndKeysTheStopRefusesSaySo) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  Station station("cancel");
  Tmux tmux("cancel");
  station.Open(tmux, 80, 24);
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("3");
  ASSERT_TRUE(tmux.WaitFor("3 complete demos")) << tmux.last();
  // A long run: 50 epochs of at least 1000 steps.
  tmux.Keys("Down Down Left Down Right");
  ASSERT_TRUE(tmux.WaitFor("min steps      < 1000 >")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("training delta")) << tmux.last();
  tmux.Keys("c");
  ASSERT_TRUE(tmux.WaitFor("cancel training delta N=1 at")) << tmux.last();
  EXPECT_TRUE(Has(tmux.last(), "and lose it? y/n")) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("training goes on")) << tmux.last();
  EXPECT_TRUE(Has(tmux.last(), "training delta")) << tmux.last();
  tmux.Keys("c");
  ASSERT_TRUE(tmux.WaitFor("and lose it? y/n")) << tmux.last();
  tmux.Keys("y");
  ASSERT_TRUE(tmux.WaitFor("cancelled")) << tmux.last();

  tmux.Keys("Space 2 '?'");
  ASSERT_TRUE(tmux.WaitFor("Keys of Collect")) << tmux.last();
  std::string help = tmux.last();
  const std::size_t record = help.find("record a demo");
  ASSERT_NE(record, std::string::npos) << help;
  EXPECT_TRUE(Has(help.substr(record, 200), "now: E-STOP latched: R releases")) << help;
  tmux.Keys("x 4");
  ASSERT_TRUE(tmux.WaitFor("trials/Enter")) << tmux.last();
  tmux.Keys("a");
  ASSERT_TRUE(tmux.WaitFor("E-STOP latched: R releases")) << tmux.last();
  EXPECT_FALSE(Has(tmux.Settled(), "no trial running")) << tmux.last();
  Quit(tmux);
  EXPECT_FALSE(tmux.Alive());
}

}  // namespace
}  // namespace bc::app::console
