// The recording loop on the mock arm, into a real store: what it read is what
// is stored, and an injected fault ends the demo cleanly (frames kept, arm
// stopped, demo marked).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "db/store.hpp"
#include "drivers/mock/mock_arm.hpp"
#include "drivers/mock/mock_camera.hpp"
#include "drivers/mock/mock_teleop.hpp"
#include "engine/recorder.hpp"

namespace bc {
namespace {

class RecordToStore : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("bc-record-" + std::to_string(::getpid()) + "-" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db"))
                .string();
    std::filesystem::remove(path_);
  }
  void TearDown() override {
    for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + ext);
  }
  std::string path_;
};

std::vector<TeleopCommand> TurnBase(int ticks) {
  TeleopCommand c;
  c.velocity[0] = 0.3;  // rad/s
  return std::vector<TeleopCommand>(ticks, c);
}

TEST_F(RecordToStore, StoresWhatTheLoopReadAndCompletes) {
  db::Store store(path_);
  mock::MockArm arm;
  mock::MockCamera camera;
  mock::MockTeleop teleop(TurnBase(6));  // then Stop
  VirtualClock clock;
  DemoInfo info;
  info.placement = "left";
  info.offset = -1;
  info.driver = "mock";
  auto writer = store.BeginDemo(info);
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, info, *writer);
  ASSERT_TRUE(r.status.ok()) << r.status.what();

  const DemoInfo stored = store.GetDemo(writer->id());
  EXPECT_EQ(stored.status, DemoStatus::kComplete);
  EXPECT_EQ(stored.frame_count, 7);
  const auto frames = store.LoadFrames(writer->id());
  ASSERT_EQ(frames.size(), 7u);
  for (int t = 0; t < 7; ++t) {
    EXPECT_EQ(frames[t].frame.rgb[0], t + 1);           // the mock camera's n-th frame
    EXPECT_NEAR(frames[t].joints[0], 0.03 * t, 1e-12);  // the mock arm echoes each command
    EXPECT_EQ(frames[t].t_ms, 100 * t);
  }
  EXPECT_TRUE(frames.back().command.Has(kButtonStop));
  EXPECT_EQ(arm.write_count(), 7);
  EXPECT_EQ(arm.estop_count(), 0);
}

TEST_F(RecordToStore, InjectedReadFaultEndsDemoCutShortWithFramesKept) {
  db::Store store(path_);
  mock::MockArm arm;
  arm.FailReadAt(5, "servo board did not answer");
  mock::MockCamera camera;
  mock::MockTeleop teleop(TurnBase(50));
  VirtualClock clock;
  auto writer = store.BeginDemo({});
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, *writer);
  EXPECT_FALSE(r.status.ok());

  const DemoInfo stored = store.GetDemo(writer->id());
  EXPECT_EQ(stored.status, DemoStatus::kCutShort);
  EXPECT_EQ(stored.frame_count, 4);  // reads 1..4 succeeded
  EXPECT_NE(stored.fault.find("servo board did not answer"), std::string::npos);
  EXPECT_EQ(store.LoadFrames(writer->id()).size(), 4u);
  EXPECT_EQ(arm.estop_count(), 1);
  const db::CheckReport check = store.Check();
  EXPECT_TRUE(check.healthy);
  ASSERT_EQ(check.cut_short_demos.size(), 1u);
}

TEST_F(RecordToStore, GarbageJointsEndDemoCutShort) {
  db::Store store(path_);
  mock::MockArm arm;
  arm.GarbageReadAt(3, mock::Garbage::kNaN);
  mock::MockCamera camera;
  mock::MockTeleop teleop(TurnBase(50));
  VirtualClock clock;
  auto writer = store.BeginDemo({});
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, *writer);
  const DemoInfo stored = store.GetDemo(writer->id());
  EXPECT_EQ(stored.status, DemoStatus::kCutShort);
  EXPECT_EQ(stored.frame_count, 2);
  EXPECT_NE(stored.fault.find("non-finite"), std::string::npos);
  EXPECT_EQ(arm.estop_count(), 1);
}

TEST_F(RecordToStore, TeleopUnpluggedEndsDemoCutShort) {
  db::Store store(path_);
  mock::MockArm arm;
  mock::MockCamera camera;
  mock::MockTeleop teleop(TurnBase(50));
  teleop.FailPollAt(8, "gamepad unplugged");
  VirtualClock clock;
  auto writer = store.BeginDemo({});
  RecordDemo(arm, camera, teleop, clock, {}, *writer);
  const DemoInfo stored = store.GetDemo(writer->id());
  EXPECT_EQ(stored.status, DemoStatus::kCutShort);
  EXPECT_EQ(stored.frame_count, 7);
  EXPECT_NE(stored.fault.find("gamepad unplugged"), std::string::npos);
  EXPECT_EQ(arm.estop_count(), 1);
}

}  // namespace
}  // namespace bc
