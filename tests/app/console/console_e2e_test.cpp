// End to end: the real binary in tmux, driven by keys as an operator would:
// two keyboard demos and one by the sim expert, training, a trial (scored
// automatically in sim) and a report export; then the store and the file.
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

namespace bc::app::console {
namespace {

std::string Shell(const std::string& command) {
  std::string out;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  pclose(p);
  return out;
}

class Tmux {
 public:
  Tmux() : socket_("bc-test-" + std::to_string(getpid())) {}
  ~Tmux() { Shell(Cmd() + " kill-server"); }
  std::string Cmd() const { return "tmux -L " + socket_; }
  void Keys(const std::string& keys) { Shell(Cmd() + " send-keys -t bc " + keys); }
  std::string Screen() { return Shell(Cmd() + " capture-pane -p -t bc"); }
  bool Alive() {
    return Shell(Cmd() + " has-session -t bc; echo rc=$?").find("rc=0") != std::string::npos;
  }
  /// Polls the screen until it shows `text` (generous deadline; no fixed sleeps).
  bool WaitFor(const std::string& text, int seconds = 30) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      last_ = Screen();
      if (last_.find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  const std::string& last() const { return last_; }

 private:
  std::string socket_;
  std::string last_;
};

TEST(ConsoleEndToEnd, CollectTrainTrialReport) {
  if (Shell("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc-console-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = (dir / "station.db").string();
  Tmux tmux;
  Shell(tmux.Cmd() + " new-session -d -s bc -x 100 -y 32 -c " + dir.string() +
        " 'TERM=xterm-256color " + BC_BINARY + " console --seed 5 --db " + db + "'");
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
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("demo 1 left complete")) << tmux.last();
  ASSERT_TRUE(tmux.WaitFor("placement right")) << tmux.last();
  tmux.Keys("r");
  ASSERT_TRUE(tmux.WaitFor("RECORDING")) << tmux.last();
  tmux.Keys("Right Right Up");
  ASSERT_TRUE(tmux.WaitFor("tick 5")) << tmux.last();
  tmux.Keys("c");
  ASSERT_TRUE(tmux.WaitFor("grip +1.")) << tmux.last();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("demo 2 right complete")) << tmux.last();
  // A third by the scripted expert (training needs 3 for train/val/test).
  tmux.Keys("e");
  ASSERT_TRUE(tmux.WaitFor("demo 3 left complete")) << tmux.last();

  // Train one quick model: delta, N=1, 1 epoch, at least 20 steps (the
  // form starts at N=8, 30 epochs, 300 steps).
  tmux.Keys("3");
  ASSERT_TRUE(tmux.WaitFor("3 complete demos")) << tmux.last();
  tmux.Keys("Down Left Left Left Left Left Down Left Left Left Left Left Down Left Left");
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
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("wrote ")) << tmux.last();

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

  std::ifstream csv(dir / "table1.csv");
  ASSERT_TRUE(csv.good());
  std::stringstream text;
  text << csv.rdbuf();
  EXPECT_NE(text.str().find("1,"), std::string::npos) << text.str();  // the N=1 row
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bc::app::console
