// Recording on the wall clock while another connection holds the store's
// write lock: the loop hands frames to a writer thread and never waits.
#include "app/services/recording.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "db/sqlite.hpp"
#include "engine/clock.hpp"
#include "tests/engine/fakes.hpp"

namespace bc::app {
namespace {

using bc::testing::FakeArm;
using bc::testing::FakeCamera;
using bc::testing::ScriptedTeleop;

TEST(RecordDemoToStore, WallClockLoopNeverWaitsOnAnotherWritersLock) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("bc-recording-lock-" + std::to_string(::getpid()) + ".db"))
                               .string();
  std::filesystem::remove(path);
  constexpr int kFrames = 20;  // 2 s at 10 Hz; the lock is held for 0.6 s of it
  {
    db::Store store(path);
    FakeArm arm;
    FakeCamera camera(arm);
    ScriptedTeleop teleop([](int t) {
      TeleopCommand c;
      c.velocity[0] = 0.2;
      if (t == kFrames - 1) c.buttons = kButtonStop;
      return c;
    });
    WallClock clock;            // 100 ms
    std::atomic<int> phase{0};  // 1: take the lock, 2: held, 3: released
    std::thread holder([&] {
      db::Connection other(path, db::OpenMode::kReadWrite);
      while (phase.load() < 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      other.Exec("BEGIN IMMEDIATE");
      phase = 2;
      std::this_thread::sleep_for(std::chrono::milliseconds(600));
      other.Exec("COMMIT");
      phase = 3;
    });
    RecordOptions options;
    options.realtime = false;
    int frames_under_lock = 0;
    options.on_tick = [&](const FrameRecord& f) {
      if (f.index == 2) {
        phase = 1;
        while (phase.load() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      } else if (phase.load() == 2) {
        ++frames_under_lock;
      }
    };
    DemoInfo info;
    info.placement = "left";
    info.driver = "fake";
    info.operator_name = "test";
    const RecordResult r = RecordDemoToStore(store, arm, camera, teleop, clock, info, options);
    holder.join();
    ASSERT_TRUE(r.status.ok()) << r.status.what();
    // The loop kept ticking while the store was held: a writer in the loop
    // would have waited out the 600 ms lock in its first Append, and the
    // ticks after it would all have come once the lock was gone. (No bound
    // on the append's time: on a loaded machine any wall time can stretch.)
    EXPECT_GE(frames_under_lock, 3);
    EXPECT_EQ(r.info.frame_count, kFrames);
    const DemoInfo stored = store.GetDemo(r.info.id);
    EXPECT_EQ(stored.status, DemoStatus::kComplete);
    EXPECT_EQ(stored.frame_count, kFrames);  // every frame, after the lock was released
    EXPECT_EQ(stored.clock, "wall");
    EXPECT_EQ(stored.late_ticks, r.info.late_ticks);
    ASSERT_TRUE(stored.worst_period_ms);
    EXPECT_GE(*stored.worst_period_ms, 90.0);
  }
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
}

}  // namespace
}  // namespace bc::app
