#pragma once
// Shared by the headless console tests that drive a real RigWorker: a
// throw-away store and a bounded wait for the worker's threads.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

namespace bc::app::console::testing {

/// A store path under the temp folder, unique per test binary and `tag`,
/// removed (with its -wal and -shm) before and after.
class TempDb {
 public:
  explicit TempDb(const std::string& tag)
      : path_((std::filesystem::temp_directory_path() /
               ("bc-" + tag + "-" + std::to_string(::getpid()) + ".db"))
                  .string()) {
    Remove();
  }
  ~TempDb() { Remove(); }
  TempDb(const TempDb&) = delete;
  TempDb& operator=(const TempDb&) = delete;
  const std::string& path() const { return path_; }

 private:
  void Remove() {
    for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + ext);
  }
  std::string path_;
};

/// Polls `done` every 10 ms until it holds or `ms` pass; its last answer.
inline bool WaitUntil(const std::function<bool()>& done, int ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace bc::app::console::testing
