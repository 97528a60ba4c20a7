// End to end: the real binary in tmux, driven by keys as an operator would:
// two keyboard demos and one by the sim expert, training, a trial (scored
// automatically in sim) and a report export; then the store and the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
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
#include "tests/test_paths.hpp"

namespace bc::app::console {
namespace {

using testing::Has;
using testing::HaveTmux;
using testing::Header;
using testing::Shell;
using testing::Tail;
using testing::Tmux;

TEST(ConsoleEndToEnd, CollectTrainTrialReport) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc-console-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = (dir / "station.db").string();
  Tmux tmux("console");
  Shell(tmux.Cmd() + " new-session -d -s bc -x 100 -y 32 -c " + dir.string() +
        " 'LC_ALL=C TERM=xterm-256color " + bc::testing::BinaryPath() + " console --seed 5 --db " +
        db + "'");
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();

  // Two demos with the keyboard: base and wrist keys, one closure, Enter keeps it.
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("Left Left Down");
  ASSERT_TRUE(tmux.WaitFor("tick 5")) << tmux.last();
  tmux.Keys("c");
  ASSERT_TRUE(tmux.WaitFor("grip +1.")) << tmux.last();
  KeepDemo(tmux);
  ASSERT_TRUE(tmux.WaitFor("demo 1 left complete")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("placement right")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("Right Right Up");
  ASSERT_TRUE(tmux.WaitFor("tick 5")) << tmux.last();
  tmux.Keys("c");
  ASSERT_TRUE(tmux.WaitFor("grip +1.")) << tmux.last();
  KeepDemo(tmux);
  ASSERT_TRUE(tmux.WaitFor("demo 2 right complete")) << tmux.last();
  // A third by the scripted expert (training needs 3 for train/val/test).
  tmux.Keys("e");
  ASSERT_TRUE(tmux.WaitFor("demo 3 left complete")) << tmux.last();

  // Train one quick model: delta, N=1, 1 epoch, at least 20 steps (the
  // form starts at N=8 within what the split serves, 30 epochs, 300 steps).
  tmux.Keys("3");
  ASSERT_TRUE(tmux.WaitFor("3 complete demos")) << tmux.last();
  // N is bounded by the split: 3 demos serve 1 (1 train, 1 val, 1 test).
  ASSERT_TRUE(tmux.WaitFor("< 1 >")) << tmux.last();
  tmux.Keys("Down Down Left Left Left Left Left Down Left Left");
  ASSERT_TRUE(tmux.WaitFor("< 20 >")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("model 1 stored", 60)) << tmux.last();

  // A trial at the fast pace, scored from ground truth.
  tmux.Keys("4");
  ASSERT_TRUE(tmux.WaitFor("< 1 delta N=1 >")) << tmux.last();
  tmux.Keys("Down Down Right");
  ASSERT_TRUE(tmux.WaitFor("fast (virtual clock)")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("scored by auto")) << tmux.last();

  // Export Table I as CSV.
  tmux.Keys("5");
  ASSERT_TRUE(tmux.WaitFor("export as")) << tmux.last();
  // The charts under Table I are braille, drawn whole even under LC_ALL=C.
  ASSERT_TRUE(tmux.WaitFor("success k/n")) << tmux.last();
  EXPECT_NE(tmux.last().find("\u2800"), std::string::npos) << tmux.last();
  EXPECT_NE(tmux.last().find("demos (log2)"), std::string::npos) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("wrote ")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("exports/station-table1.csv")) << tmux.last();

  tmux.Keys("q");
  for (int i = 0; i < 100 && tmux.Alive(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_FALSE(tmux.Alive());

  db::Store store = db::Store::OpenExisting(db);
  const auto demos = store.ListDemos();
  ASSERT_EQ(demos.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(demos[i].status, DemoStatus::kComplete);
    EXPECT_EQ(demos[i].operator_name, "console");
    EXPECT_EQ(demos[i].notes, "keyboard");
    EXPECT_GE(demos[i].frame_count, 6);
    EXPECT_GT(demos[i].achieved_hz, 0.0);
  }
  EXPECT_EQ(demos[0].placement, "left");
  EXPECT_EQ(demos[1].placement, "right");
  EXPECT_EQ(demos[2].operator_name, "expert-sim");
  // The keyboard moved the base and closed the gripper while recording.
  const auto frames = store.LoadFrames(demos[0].id);
  double base_speed = 0.0, grip_speed = 0.0;
  for (const FrameRecord& f : frames) {
    base_speed = std::max(base_speed, f.command.velocity[0]);
    grip_speed = std::max(grip_speed, f.command.velocity[kGripper]);
  }
  EXPECT_GT(base_speed, 0.0);
  EXPECT_GT(grip_speed, 0.0);
  EXPECT_TRUE(frames.back().command.Has(kButtonStop));
  ASSERT_EQ(store.ListModels().size(), 1u);
  const auto trials = store.ListTrials();
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_NE(trials[0].outcome, TrialOutcome::kRunning);
  EXPECT_EQ(trials[0].scorer, "auto");
  EXPECT_EQ(trials[0].step_count, 100);

  std::ifstream csv(dir / "exports" / "station-table1.csv");
  ASSERT_TRUE(csv.good());
  std::stringstream text;
  text << csv.rdbuf();
  EXPECT_NE(text.str().find("1,"), std::string::npos) << text.str();  // the N=1 row
  std::filesystem::remove_all(dir);
}

// A new operator at 80x24, the smallest terminal the console supports:
// `bcstation --db F` opens the console, `?` lists the screen's keys, every
// key of Collect is on the two-row key line, q while recording asks first;
// and at 50x12 the console says the terminal is too small.
TEST(ConsoleEndToEnd, HelpOverlayKeyLineAndSmallTerminal) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc-console-help-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = (dir / "station.db").string();
  Tmux tmux("help");
  Shell(tmux.Cmd() + " new-session -d -s bc -x 80 -y 24 -c " + dir.string() +
        " 'TERM=xterm-256color " + bc::testing::BinaryPath() + " --seed 5 --db " + db + "'");
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("after keep: next side")) << tmux.last();
  const std::string keys = Tail(tmux.last(), 2);
  for (const char* item :
       {"SPC:STOP", "r:record", "Enter:keep", "d:redo", "e:expert", "n:side", "p:offset",
        "\u2190\u2192:base", "\u2191\u2193:wrist", "PgUp/Dn:shoulder", "Home/End:elbow",
        ",.:rotate", "c/o:grip", "x:halt", "h:home", "?:help", "q:quit"}) {
    EXPECT_NE(keys.find(item), std::string::npos) << item << " not in the key line:\n" << keys;
  }
  tmux.Keys("'?'");
  ASSERT_TRUE(tmux.WaitFor("Keys of Collect")) << tmux.last();
  EXPECT_NE(tmux.last().find("Left/Right: base"), std::string::npos) << tmux.last();
  EXPECT_NE(tmux.last().find("Up/Down: wrist"), std::string::npos) << tmux.last();
  tmux.Keys("x");  // any key closes it
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  tmux.Keys("Left");  // refused while idle, with the reason
  ASSERT_TRUE(tmux.WaitFor("not recording: r starts a demo")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("q");
  ASSERT_TRUE(tmux.WaitFor("as cut short? y/n")) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("quit cancelled")) << tmux.last();
  EXPECT_TRUE(tmux.Alive());
  // It never closed: Enter asks before keeping it; n goes on recording.
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("demo never closed: keep it anyway? y/n")) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("still recording")) << tmux.last();
  EXPECT_NE(tmux.last().find("RECORDING"), std::string::npos) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("keep it anyway? y/n")) << tmux.last();
  tmux.Keys("y");
  ASSERT_TRUE(tmux.WaitFor("demo 1 left complete")) << tmux.last();

  Shell(tmux.Cmd() + " resize-window -t bc -x 50 -y 12");
  ASSERT_TRUE(tmux.WaitFor("terminal too small (need 80x24, have 50x12)")) << tmux.last();
  Shell(tmux.Cmd() + " resize-window -t bc -x 80 -y 24");
  ASSERT_TRUE(tmux.WaitFor("placement right")) << tmux.last();
  tmux.Keys("q");
  for (int i = 0; i < 100 && tmux.Alive(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_FALSE(tmux.Alive());
  std::filesystem::remove_all(dir);
}

// The tester's keys: queued teleop and Space, then Enter on Trials; the stop
// holds the pose, every move is refused with the reason, and only R then y
// releases it, moving nothing.
TEST(ConsoleEndToEnd, EmergencyStopLatchesHoldsAndReleasesOnlyWhenConfirmed) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc-estop-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = (dir / "station.db").string();
  Tmux tmux("estop");
  Shell(tmux.Cmd() + " new-session -d -s bc -x 80 -y 24 -c " + dir.string() +
        " 'TERM=xterm-256color " + bc::testing::BinaryPath() + " console --seed 5 --db " + db +
        "'");
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("Left Left");
  ASSERT_TRUE(tmux.WaitFor("tick 12")) << tmux.last();
  tmux.Keys("Left Left Left Space");
  ASSERT_TRUE(tmux.WaitFor("E-STOP: held at base +0.")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("demo 1 left cut_short")) << tmux.last();
  const std::string held = Header(tmux.last());
  EXPECT_NE(held.find("E-STOP: held at base +0.20"), std::string::npos) << held;
  EXPECT_NE(tmux.last().find("state   E-STOP latched: R releases"), std::string::npos)
      << tmux.last();
  EXPECT_EQ(tmux.last().find("ready"), std::string::npos) << tmux.last();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  EXPECT_EQ(Header(tmux.Screen()), held);  // nothing queued moved it

  // Space then Enter on Trials starts nothing; r on Collect neither.
  tmux.Keys("4");
  ASSERT_TRUE(tmux.WaitFor("Trials")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("E-STOP latched: R releases")) << tmux.last();
  EXPECT_EQ(tmux.last().find("RUNNING"), std::string::npos) << tmux.last();
  tmux.Keys("2 r");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(tmux.Screen().find("RECORDING"), std::string::npos) << tmux.last();

  // The release needs its key and the confirmation.
  tmux.Keys("R");
  ASSERT_TRUE(tmux.WaitFor("y releases")) << tmux.last();
  tmux.Keys("n");
  ASSERT_TRUE(tmux.WaitFor("release cancelled")) << tmux.last();
  EXPECT_EQ(Header(tmux.last()), held);
  tmux.Keys("R");
  ASSERT_TRUE(tmux.WaitFor("y releases")) << tmux.last();
  tmux.Keys("y");
  ASSERT_TRUE(tmux.WaitFor("E-STOP released")) << tmux.last();
  EXPECT_EQ(Header(tmux.last()).find("E-STOP"), std::string::npos) << tmux.last();
  EXPECT_NE(tmux.last().find("base +0.20"), std::string::npos) << tmux.last();  // not moved

  tmux.Keys("q");
  for (int i = 0; i < 100 && tmux.Alive(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_FALSE(tmux.Alive());
  db::Store store = db::Store::OpenExisting(db);
  const auto demos = store.ListDemos();
  ASSERT_EQ(demos.size(), 1u);
  EXPECT_EQ(demos[0].status, DemoStatus::kCutShort);
  EXPECT_EQ(demos[0].fault.rfind("emergency stop", 0), 0u) << demos[0].fault;
  EXPECT_TRUE(store.ListTrials().empty());
  std::filesystem::remove_all(dir);
}

// At 80x24: a trial aborted with a, one stopped with Space (released with R
// y); Reports' Table I counts neither and its note says so; then 3 trials per
// Enter run 3 trials and end with the series' summary.
TEST(ConsoleEndToEnd, AbortedAndStoppedTrialsAreNotCountedAndASeriesRunsN) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc-series-e2e-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = (dir / "station.db").string();
  Tmux tmux("series");
  Shell(tmux.Cmd() + " new-session -d -s bc -x 80 -y 24 -c " + dir.string() +
        " 'TERM=xterm-256color " + bc::testing::BinaryPath() + " console --seed 5 --db " + db +
        "'");
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
  for (const char* demo :
       {"demo 1 left complete", "demo 2 right complete", "demo 3 left complete"}) {
    tmux.Keys("e");
    ASSERT_TRUE(tmux.WaitFor(demo)) << tmux.last();
  }
  tmux.Keys("3");
  ASSERT_TRUE(tmux.WaitFor("< 1 >")) << tmux.last();
  tmux.Keys("Down Down Left Left Left Left Left Down Left Left");
  ASSERT_TRUE(tmux.WaitFor("< 20 >")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("model 1 stored", 60)) << tmux.last();

  // Real-time pace: a trial takes 10 s, time enough to abort it.
  tmux.Keys("4");
  ASSERT_TRUE(tmux.WaitFor("< 1 delta N=1 >")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("RUNNING")) << tmux.last();
  tmux.Keys("a");
  ASSERT_TRUE(tmux.WaitFor("not counted in k/n")) << tmux.last();
  EXPECT_NE(tmux.last().find("r reruns this scene"), std::string::npos) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("RUNNING")) << tmux.last();
  tmux.Keys("Space");
  ASSERT_TRUE(tmux.WaitFor("estopped")) << tmux.last();
  EXPECT_EQ(Header(tmux.last()).rfind("E-STOP", 0), 0u) << tmux.last();
  tmux.Keys("r");  // the rerun moves the arm: refused under the stop
  ASSERT_TRUE(tmux.WaitFor("E-STOP latched: R releases")) << tmux.last();
  EXPECT_EQ(tmux.last().find("RUNNING"), std::string::npos) << tmux.last();
  tmux.Keys("R");
  ASSERT_TRUE(tmux.WaitFor("y releases")) << tmux.last();
  tmux.Keys("y");
  ASSERT_TRUE(tmux.WaitFor("E-STOP released")) << tmux.last();

  tmux.Keys("5");
  ASSERT_TRUE(tmux.WaitFor("not counted in k/n (1 demo delta:")) << tmux.last();
  std::string note = tmux.last();  // the note, wrapped: its lines joined
  for (std::size_t at = note.find(" \n"); at != std::string::npos; at = note.find(" \n")) {
    note.erase(at, 1);
  }
  std::replace(note.begin(), note.end(), '\n', ' ');
  EXPECT_NE(note.find("(1 demo delta: 1 aborted, 1 e-stopped)."), std::string::npos) << note;
  EXPECT_NE(tmux.last().find("    1 "), std::string::npos) << tmux.last();  // the N=1 row
  EXPECT_EQ(tmux.last().find("/1 "), std::string::npos) << tmux.last();     // k/n counts neither
  EXPECT_EQ(tmux.last().find("/2 "), std::string::npos) << tmux.last();

  // 3 trials per Enter at the fast pace: the count is the form's last field.
  tmux.Keys("4");
  ASSERT_TRUE(tmux.WaitFor("trials/Enter")) << tmux.last();
  tmux.Keys("Down Down Right Down Right Right");
  ASSERT_TRUE(tmux.WaitFor("trials/Enter   < 3 >")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("fast (virtual clock)")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("series  3 trials: ", 60)) << tmux.last();
  tmux.Keys("5");
  ASSERT_TRUE(tmux.WaitFor("/3 ")) << tmux.last();  // the three are counted

  tmux.Keys("q");
  for (int i = 0; i < 100 && tmux.Alive(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_FALSE(tmux.Alive());
  db::Store store = db::Store::OpenExisting(db);
  const auto trials = store.ListTrials();
  ASSERT_EQ(trials.size(), 5u);
  EXPECT_EQ(trials[0].outcome, TrialOutcome::kAborted);
  EXPECT_EQ(trials[1].outcome, TrialOutcome::kEstopped);
  for (int i = 2; i < 5; ++i) {
    EXPECT_TRUE(IsScored(trials[i].outcome)) << i;
    EXPECT_EQ(trials[i].step_count, 100);
  }
  EXPECT_NE(trials[2].seed, trials[3].seed);
  std::filesystem::remove_all(dir);
}

// A kept demo can be excluded at the console, asked first and with its
// reason stored; the counts show it and training leaves it out. X again
// includes it. A restart goes on at the side with fewer demos.
TEST(ConsoleEndToEnd, XExcludesTheLastDemoAndARestartGoesOnAtTheSideWithFewer) {
  if (Shell("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  const testing::Station station("exclude", false);  // an empty folder, removed at the end
  const std::filesystem::path& dir = station.dir();
  const std::string db = (dir / "station.db").string();
  const std::string start = " 'TERM=xterm-256color " + std::string(bc::testing::BinaryPath()) +
                            " console --seed 5 --db " + db + "'";
  {
    Tmux tmux("exclude");
    Shell(tmux.Cmd() + " new-session -d -s bc -x 80 -y 24 -c " + dir.string() + start);
    ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
    tmux.Keys("2");
    ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
    tmux.Keys("e");
    ASSERT_TRUE(tmux.WaitFor("demo 1 left complete")) << tmux.last();
    tmux.Keys("e");
    ASSERT_TRUE(tmux.WaitForScreen([](const std::string& screen) {
      return screen.find("last    demo 2 ") != std::string::npos &&
             screen.find(" complete, ") != std::string::npos;
    })) << tmux.last();
    tmux.Keys("X");
    ASSERT_TRUE(tmux.WaitFor("exclude demo 2 from training, pools and exports")) << tmux.last();
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitFor("demo 2 excluded: at the console:")) << tmux.last();
    ASSERT_TRUE(tmux.WaitFor("EXCLUDED")) << tmux.last();
    tmux.Keys("X");
    ASSERT_TRUE(tmux.WaitFor("include demo 2 again")) << tmux.last();
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitFor("demo 2 included again")) << tmux.last();
    tmux.Keys("X");
    ASSERT_TRUE(tmux.WaitFor("exclude demo 2")) << tmux.last();
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitFor("demo 2 excluded")) << tmux.last();
    tmux.Keys("e");
    ASSERT_TRUE(tmux.WaitFor("demo 3 left complete")) << tmux.last();
    tmux.Keys("q");
    for (int i = 0; i < 50 && tmux.Alive(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  {
    const db::Store store = db::Store::OpenReadOnly(db);
    const DemoInfo d = store.GetDemo(2);
    ASSERT_TRUE(d.excluded);
    EXPECT_EQ(store.ExclusionLog(2).size(), 3u);  // excluded, included, excluded: all kept
    EXPECT_EQ(d.source, kSourceSimOperator);
  }
  // Left has 2 complete demos, right none that counts (demo 2 is excluded):
  // the restart goes on at right, the side with fewer, not at left.
  Tmux tmux("exclude-again");
  Shell(tmux.Cmd() + " new-session -d -s bc -x 80 -y 24 -c " + dir.string() + start);
  ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
  tmux.Keys("2");
  ASSERT_TRUE(tmux.WaitFor("placement right")) << tmux.last();
  tmux.Keys("e");
  ASSERT_TRUE(tmux.WaitFor("demo 4 right complete")) << tmux.last();
}

// P on Collect replays the last demo (it asks first): in the simulator in
// the demo's own scene, and in a rehearsal through the real driver, each
// stored as a replay of the demo; the stop cuts one short.
TEST(ConsoleEndToEnd, PReplaysTheLastDemoInTheSimulatorAndThroughTheRehearsalWire) {
  if (Shell("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  const testing::Station station("replay", false);
  const std::filesystem::path& dir = station.dir();
  const std::string db = (dir / "station.db").string();
  {
    Tmux tmux("replay");
    Shell(tmux.Cmd() + " new-session -d -s bc -x 80 -y 24 -c " + dir.string() +
          " 'TERM=xterm-256color " + std::string(bc::testing::BinaryPath()) +
          " console --seed 5 --db " + db + "'");
    ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
    tmux.Keys("2");
    ASSERT_TRUE(tmux.WaitFor("placement left")) << tmux.last();
    tmux.Keys("P");
    ASSERT_TRUE(tmux.WaitFor("no demo yet this session")) << tmux.last();
    tmux.Keys("e");
    ASSERT_TRUE(tmux.WaitFor("demo 1 left complete")) << tmux.last();
    tmux.Keys("P");
    ASSERT_TRUE(tmux.WaitFor("replay demo 1 in the simulator")) << tmux.last();
    tmux.Keys("n");  // any key but y: nothing moves
    ASSERT_TRUE(tmux.WaitFor("demo 1 not replayed")) << tmux.last();
    tmux.Keys("P");
    ASSERT_TRUE(tmux.WaitFor("replay demo 1 in the simulator")) << tmux.last();
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitFor("REPLAYING")) << tmux.last();
    ASSERT_TRUE(tmux.WaitFor("replay 1 of demo 1 complete", 30)) << tmux.last();
    tmux.Keys("q");
    for (int i = 0; i < 50 && tmux.Alive(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  {
    Tmux tmux("replay-rehearsal");
    Shell(tmux.Cmd() + " new-session -d -s bc -x 80 -y 24 -c " + dir.string() +
          " 'TERM=xterm-256color " + std::string(bc::testing::BinaryPath()) +
          " console --arm rehearsal --baud 115200 --seed 5 --db " + db + "'");
    ASSERT_TRUE(tmux.WaitFor("1 Station")) << tmux.last();
    tmux.Keys("h");
    ASSERT_TRUE(tmux.WaitFor("shoulder last? y/n")) << tmux.last();
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitFor("home: at the start pose", 30)) << tmux.last();
    tmux.Keys("2");
    tmux.Keys("r");
    ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    tmux.Keys("Enter");
    ASSERT_TRUE(tmux.WaitFor("keep it anyway")) << tmux.last();  // it never closed
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitForScreen([](const std::string& screen) {
      return screen.find("last    demo 2 ") != std::string::npos &&
             screen.find(" complete, ") != std::string::npos;
    })) << tmux.last();
    tmux.Keys("P");
    ASSERT_TRUE(tmux.WaitFor("replay demo 2 on the arm")) << tmux.last();
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitFor("replay 2 of demo 2 complete", 30)) << tmux.last();
    tmux.Keys("P");
    ASSERT_TRUE(tmux.WaitFor("replay demo 2 on the arm")) << tmux.last();
    tmux.Keys("y");
    ASSERT_TRUE(tmux.WaitFor("REPLAYING")) << tmux.last();
    tmux.Keys("Space");
    ASSERT_TRUE(tmux.WaitFor("replay 3 of demo 2 cut_short", 30)) << tmux.last();
    tmux.Keys("q");
    for (int i = 0; i < 50 && tmux.Alive(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  const db::Store store = db::Store::OpenReadOnly(db);
  const std::vector<ReplayInfo> replays = store.ListReplays();
  ASSERT_EQ(replays.size(), 3u);
  EXPECT_EQ(replays[0].demo_id, 1);
  EXPECT_EQ(replays[0].driver, "sim");
  EXPECT_EQ(replays[0].status, "complete");
  EXPECT_EQ(replays[1].driver, "rehearsal");
  EXPECT_EQ(replays[1].status, "complete");
  EXPECT_EQ(replays[2].status, "cut_short");
  EXPECT_EQ(store.GetDemo(2).driver, "rehearsal");
}

}  // namespace
}  // namespace bc::app::console
