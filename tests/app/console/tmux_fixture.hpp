#pragma once
// Shared by the console's end-to-end tests: the real binary in tmux, driven
// by keys as an operator would, the screen read back with capture-pane; and
// a folder with a store of sim demos and a quick model to open it on.
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "tests/test_paths.hpp"

namespace bc::app::console::testing {

/// `command`'s stdout and stderr.
inline std::string Shell(const std::string& command) {
  std::string out;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  pclose(p);
  return out;
}

inline bool HaveTmux() { return !Shell("command -v tmux").empty(); }

/// A tmux server of its own (socket named after `tag` and the process) with
/// one session "bc"; killed with the object.
class Tmux {
 public:
  explicit Tmux(const std::string& tag)
      : socket_("bc-e2e-" + tag + "-" + std::to_string(::getpid())) {}
  ~Tmux() {
    Shell(Cmd() + " kill-server");
    // kill-server ends the server but leaves its socket file behind.
    const char* dir = std::getenv("TMUX_TMPDIR");
    std::error_code ignored;
    std::filesystem::remove(std::filesystem::path(dir != nullptr && *dir != '\0' ? dir : "/tmp") /
                                ("tmux-" + std::to_string(::getuid())) / socket_,
                            ignored);
  }
  Tmux(const Tmux&) = delete;
  Tmux& operator=(const Tmux&) = delete;
  std::string Cmd() const { return "tmux -L " + socket_; }
  void Keys(const std::string& keys) { Shell(Cmd() + " send-keys -t bc " + keys); }
  std::string Screen() { return Shell(Cmd() + " capture-pane -p -t bc"); }
  void Resize(int cols, int rows) {
    Shell(Cmd() + " resize-window -t bc -x " + std::to_string(cols) + " -y " +
          std::to_string(rows));
  }
  bool Alive() {
    return Shell(Cmd() + " has-session -t bc; echo rc=$?").find("rc=0") != std::string::npos;
  }
  /// Polls the screen until it shows `text` (generous deadline; no fixed sleeps).
  bool WaitFor(const std::string& text, int seconds = 30) {
    return WaitUntil([&] { return last_.find(text) != std::string::npos; }, seconds);
  }
  /// Polls the screen until it no longer shows `text`.
  bool WaitGone(const std::string& text, int seconds = 30) {
    return WaitUntil([&] { return last_.find(text) == std::string::npos; }, seconds);
  }
  /// Polls the screen until `done(screen)` holds: for values that move (a
  /// frame count), which an exact text can miss between two captures.
  template <typename Done>
  bool WaitForScreen(Done done, int seconds = 30) {
    return WaitUntil([&] { return done(last_); }, seconds);
  }
  /// The screen once it has stopped changing for a moment.
  std::string Settled() {
    std::string prev = Screen();
    for (int i = 0; i < 20; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      last_ = Screen();
      if (last_ == prev) return last_;
      prev = last_;
    }
    return last_;
  }
  const std::string& last() const { return last_; }

 private:
  template <typename Done>
  bool WaitUntil(Done done, int seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      last_ = Screen();
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    // Once more after the deadline: a test process that was itself held up
    // past it judges the screen as it is now, not as it was before.
    last_ = Screen();
    return done();
  }
  std::string socket_;
  std::string last_;
};

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The header (first line) of a captured screen.
inline std::string Header(const std::string& screen) { return screen.substr(0, screen.find('\n')); }

/// The last `n` lines of a captured screen.
inline std::string Tail(const std::string& screen, int n) {
  std::size_t at = screen.size();
  if (at > 0 && screen[at - 1] == '\n') --at;
  for (int i = 0; i < n && at != std::string::npos && at > 0; ++i) at = screen.rfind('\n', at - 1);
  return at == std::string::npos ? screen : screen.substr(at + 1);
}

/// The count of `part` in `text`.
inline int Count(const std::string& text, const std::string& part) {
  int n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

/// A fresh folder under the temp folder; `seed_store`: with a store of 3 sim
/// demos and one quick model (by the command line), else none yet.
class Station {
 public:
  explicit Station(const std::string& tag, bool seed_store = true)
      : dir_(std::filesystem::temp_directory_path() /
             ("bc-e2e-" + tag + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    if (!seed_store) return;
    const std::string bin = bc::testing::BinaryPath();
    Shell("cd " + dir_.string() + " && " + bin +
          " collect --sim --count 3 --seed 0 --db station.db --quiet && " + bin +
          " train --rep delta --demos 1 --epochs 1 --min-steps 20 --db station.db --quiet");
  }
  ~Station() { std::filesystem::remove_all(dir_); }
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;
  const std::filesystem::path& dir() const { return dir_; }
  /// For a failure message: the store's demos as `demos list` prints them
  /// (a demo being recorded shows the frames committed so far) and the
  /// scheduling and state of every thread of the console on this store.
  std::string Diagnose() const {
    const std::string bin = bc::testing::BinaryPath();
    return "demos list:\n" + Shell(bin + " demos list --db " + db()) +
           "console threads (tid, class, rt priority, %cpu, state, wait channel):\n" +
           Shell("for p in $(pgrep -f 'console --seed 5 --db " + db() +
                 "'); do ps -L -o tid=,cls=,rtprio=,pcpu=,stat=,wchan:24= -p $p; done");
  }
  std::string db() const { return (dir_ / "station.db").string(); }
  /// Opens `bcstation console --seed 5` on the store in `tmux` at cols x rows;
  /// `env` goes before it, `after` runs in the pane's shell once it exits (so
  /// its last words stay readable). Both go inside double quotes to the
  /// shell that runs tmux: write `\$?` for the pane's own `$?`.
  void Open(Tmux& tmux, int cols, int rows, const std::string& after = "",
            const std::string& env = "") const {
    std::string run = env + (env.empty() ? "" : " ") + "TERM=xterm-256color " +
                      bc::testing::BinaryPath() + " console --seed 5 --db " + db();
    if (!after.empty()) run += "; " + after;
    Shell(tmux.Cmd() + " new-session -d -s bc -x " + std::to_string(cols) + " -y " +
          std::to_string(rows) + " -c " + dir_.string() + " \"" + run + "\"");
  }

 private:
  std::filesystem::path dir_;
};

/// q, then up to 10 s for the console to close.
inline void Quit(Tmux& tmux) {
  tmux.Keys("q");
  for (int i = 0; i < 100 && tmux.Alive(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

/// Enter keeps the demo being recorded; one that never closed while centred
/// is asked about first ("keep it anyway? y/n"), answered y.
inline void KeepDemo(Tmux& tmux) {
  tmux.Keys("Enter");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string screen = tmux.Screen();
    if (screen.find("keep it anyway? y/n") != std::string::npos) {
      tmux.Keys("y");
      return;
    }
    if (screen.find("RECORDING") == std::string::npos) return;  // kept without a question
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace bc::app::console::testing
