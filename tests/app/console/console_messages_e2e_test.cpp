// End to end in tmux, what an operator found at 80x24 and 120x40: notices
// that outlived their truth (a "wrote" on every screen forever, no word after
// n to a replace question, a quit question frozen at its frame count and drawn
// twice), camera panels too small to centre the plant while recording and
// narrowed by a long text line, and Ctrl-C in help and its exit status.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <regex>
#include <string>
#include <thread>

#include "tests/app/console/tmux_fixture.hpp"

namespace bc::app::console {
namespace {

using testing::Count;
using testing::Has;
using testing::HaveTmux;
using testing::Quit;
using testing::Station;
using testing::Tmux;

/// The widest run of camera cells (U+2580, the colour half block) on any row:
/// the side of the widest panel on screen.
int PanelColumns(const std::string& screen) {
  static const std::string kCell = "\u2580";
  int best = 0, run = 0;
  for (std::size_t at = 0; at < screen.size();) {
    if (screen.compare(at, kCell.size(), kCell) == 0) {
      best = std::max(best, ++run);
      at += kCell.size();
    } else {
      run = 0;
      ++at;
    }
  }
  return best;
}

/// The frame count the quit question names ("keep 34 frames"), or -1.
int QuitFrames(const std::string& screen) {
  std::smatch m;
  static const std::regex kKeep("keep ([0-9]+) frames as cut short");
  return std::regex_search(screen, m, kKeep) ? std::stoi(m[1]) : -1;
}

// A notice belongs to the screen it was made on and expires; answering n to
// the replace question says what was kept; a question is drawn once, on the
// modal line, and the quit question counts the frames as they are recorded.
TEST(ConsoleMessages, NoticesKeepToTheirScreenAndExpireAndQuestionsShowOnceAndLive) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  Station station("notices");
  Tmux tmux("notices");
  station.Open(tmux, 80, 24);
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("5");
  ASSERT_TRUE(tmux.WaitFor("export as")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("wrote ")) << tmux.last();
  tmux.Keys("1");
  ASSERT_TRUE(tmux.WaitFor("demo placement")) << tmux.last();
  EXPECT_TRUE(tmux.WaitGone("wrote ", 2)) << tmux.last();  // not on another screen
  tmux.Keys("5");
  ASSERT_TRUE(tmux.WaitFor("export as")) << tmux.last();
  EXPECT_FALSE(Has(tmux.last(), "wrote ")) << tmux.last();  // nor back on its own

  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("replace exports/station-table1.csv? y/n")) << tmux.last();
  EXPECT_EQ(Count(tmux.Settled(), "replace exports/station-table1.csv?"), 1) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("export cancelled: kept exports/station-table1.csv")) << tmux.last();
  // It expires on its own (kNoticeLife) while nothing else happens.
  EXPECT_TRUE(tmux.WaitGone("export cancelled", 6 + 10)) << tmux.last();

  // The quit question while recording: once, and the count goes on.
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement right")) << tmux.last();  // the side with fewer demos
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("q");
  ASSERT_TRUE(tmux.WaitFor("frames as cut short? y/n")) << tmux.last();
  const int first = QuitFrames(tmux.last());
  EXPECT_EQ(Count(tmux.last(), "frames as cut short?"), 1) << tmux.last();
  // Live: the count goes on, 10 more frames within 30 s. A count is compared,
  // not matched as text: at 10 Hz a capture can fall between two values.
  ASSERT_GE(first, 0) << tmux.last();
  // The question comes within a few ticks of r; a count far past that is a
  // clue to a loop that ran ahead or a screen that lagged: say what it was.
  if (first > 50) std::fprintf(stderr, "first count %d\n%s", first, station.Diagnose().c_str());
  ASSERT_TRUE(tmux.WaitForScreen([&](const std::string& s) { return QuitFrames(s) >= first + 10; }))
      << "first count " << first << "\n"
      << tmux.last() << station.Diagnose();
  EXPECT_EQ(Count(tmux.last(), "frames as cut short?"), 1) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("quit cancelled")) << tmux.last();
  KeepDemo(tmux);
  ASSERT_TRUE(tmux.WaitFor("left complete")) << tmux.last();

  // A trial's quit question: once.
  tmux.Keys("4");
  ASSERT_TRUE(tmux.WaitFor("< 1 delta N=1 >")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("RUNNING")) << tmux.last();
  tmux.Keys("q");
  ASSERT_TRUE(tmux.WaitFor("trial running: quit and store it as aborted? y/n")) << tmux.last();
  EXPECT_EQ(Count(tmux.Settled(), "quit and store it as aborted?"), 1) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("quit cancelled")) << tmux.last();
  tmux.Keys("a");
  ASSERT_TRUE(tmux.WaitFor("not counted in k/n")) << tmux.last();
  Quit(tmux);
  EXPECT_FALSE(tmux.Alive());
}

// At 80x24 the live view had about 10 columns while recording (the text's
// longest line took the rest): now the panels are sized from the terminal,
// the reference gives way while recording, and a long text line wraps.
TEST(ConsoleLayout, RecordingAt80x24GivesTheLiveViewRoomAndTextNeverNarrowsThePanels) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  Station station("layout");
  Tmux tmux("layout");
  station.Open(tmux, 80, 24);
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement right")) << tmux.last();  // the side with fewer demos
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  std::string screen = tmux.Settled();
  EXPECT_TRUE(Has(screen, "reference left")) << screen;  // idle: both, to compare
  const int idle = PanelColumns(screen);
  EXPECT_GE(idle, 16) << screen;
  tmux.Keys("Left");  // refused: a notice line
  ASSERT_TRUE(tmux.WaitFor("not recording: r starts a demo")) << tmux.last();
  EXPECT_EQ(PanelColumns(tmux.Settled()), idle) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("tick 5")) << tmux.last();
  screen = tmux.Settled();
  EXPECT_GE(PanelColumns(screen), 30) << screen;  // the live view, big enough to centre by
  EXPECT_FALSE(Has(screen, "reference left")) << screen;
  KeepDemo(tmux);
  ASSERT_TRUE(tmux.WaitFor("demo 4 left complete")) << tmux.last();
  // A trial's panels keep their captions whole.
  tmux.Keys("4");
  ASSERT_TRUE(tmux.WaitFor("< 1 delta N=1 >")) << tmux.last();
  EXPECT_TRUE(Has(tmux.Settled(), "policy view")) << tmux.last();

  // At 120x40 both panels stay while recording, each as wide as at 80x24 alone.
  tmux.Resize(120, 40);
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement right")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("tick 5")) << tmux.last();
  screen = tmux.Settled();
  EXPECT_TRUE(Has(screen, "reference right")) << screen;
  EXPECT_GE(PanelColumns(screen), 30) << screen;
  KeepDemo(tmux);
  ASSERT_TRUE(tmux.WaitFor("right complete")) << tmux.last();
  Quit(tmux);
  EXPECT_FALSE(tmux.Alive());
}

// Ctrl-C while help is open asks the quit question as on the screen (it only
// closed help); the second Ctrl-C forces the quit, exits 130 and says what it kept.
TEST(ConsoleMessages, CtrlCInHelpAsksToQuitAndAForcedQuitExits130) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  Station station("ctrlc-help", false);
  Tmux tmux("ctrlc-help");
  station.Open(tmux, 80, 24, "echo console-exited-\\$?; sleep 60");
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("'?'");
  ASSERT_TRUE(tmux.WaitFor("Keys of Collect")) << tmux.last();
  EXPECT_TRUE(Has(tmux.last(), "next sim bench")) << tmux.last();  // b is in help
  tmux.Keys("C-c");
  ASSERT_TRUE(tmux.WaitFor("frames as cut short? y/n")) << tmux.last();
  EXPECT_FALSE(Has(tmux.last(), "Keys of Collect")) << tmux.last();
  tmux.Keys("C-c");
  ASSERT_TRUE(tmux.WaitFor("console-exited-130")) << tmux.last();
  EXPECT_TRUE(Has(tmux.last(), "bcstation: quit (forced by Ctrl-C): the demo was kept as cut short"))
      << tmux.last();
}

}  // namespace
}  // namespace bc::app::console
