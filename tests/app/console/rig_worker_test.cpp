// The rig worker on "hardware" whose port has dropped: the idle preview
// reconnects it (at most once a second) and the arm comes back.
#include "app/console/rig_worker.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "drivers/mock/mock_camera.hpp"

namespace bc::app::console {
namespace {

// An arm whose port is gone until reconnected: the first reconnect finds the
// board still unplugged, the second succeeds.
class DroppedArm final : public Arm {
 public:
  std::atomic<bool> dropped{true};
  std::atomic<int> attempts{0};
  Status Read(Joints& out) override {
    if (dropped) return Status::Fault(StatusCode::kDisconnected, "port closed (vanished)");
    out = Joints{0.1, 0, 0, 0, 0, 0};
    return {};
  }
  Status Write(const Joints&) override {
    return dropped ? Status::Fault(StatusCode::kDisconnected, "port closed (vanished)") : Status{};
  }
  Status EmergencyStop() override { return {}; }
  const JointLimits& Limits() const override { return kAl5dLimits; }
  std::string Describe() const override { return "dropped arm"; }
  Status OnRecover() override {
    if (++attempts >= 2) dropped = false;
    return dropped ? Status::Fault(StatusCode::kDisconnected, "no answer to VER") : Status{};
  }
};

TEST(RigWorker, IdlePreviewReconnectsADroppedArm) {
  const std::string db =
      (std::filesystem::temp_directory_path() / ("bc-rig-" + std::to_string(::getpid()) + ".db"))
          .string();
  std::filesystem::remove(db);
  auto arm = std::make_unique<DroppedArm>();
  DroppedArm* raw = arm.get();
  auto hw = std::make_unique<Hardware>();
  hw->arm = std::move(arm);
  hw->camera = std::make_unique<mock::MockCamera>();
  RigOptions options;
  options.db_path = db;
  options.hardware = std::move(hw);
  {
    RigWorker rig(std::move(options));
    bool back = false;
    for (int i = 0; i < 100 && !back; ++i) {  // up to 5 s
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const RigStatus s = rig.Status();
      back = s.joints_ok && s.joints[0] == 0.1;
    }
    EXPECT_TRUE(back);
    EXPECT_EQ(raw->attempts.load(), 2);  // one a second, not one a tick
    EXPECT_NE(rig.Status().fault.find("vanished"), std::string::npos);  // what happened stays shown
  }
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);
}

}  // namespace
}  // namespace bc::app::console
