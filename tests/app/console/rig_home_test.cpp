// Home on hardware whose servos have no pulse yet: nothing moves until the
// operator answered y to the question naming the park pose (a second Home,
// a held key or any other key is no answer); then the servos come up (the
// driver's BringUp) and homing reports the pose it reached.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "app/console/console_app.hpp"
#include "app/console/rig_worker.hpp"
#include "drivers/mock/mock_arm.hpp"
#include "drivers/mock/mock_camera.hpp"
#include "drivers/sim/sim_world.hpp"

namespace bc::app::console {
namespace {

struct Servos {
  std::atomic<bool> off{true};
  std::atomic<int> bring_ups{0};
};

RigOptions HardwareOptions(const std::string& db, Servos& servos, mock::MockArm*& raw) {
  Joints near = sim::kStartPose;
  near[kBase] += 0.1;  // one tick from the start pose
  auto arm = std::make_unique<mock::MockArm>(near);
  raw = arm.get();
  auto hw = std::make_unique<Hardware>();
  hw->arm = std::move(arm);
  hw->camera = std::make_unique<mock::MockCamera>();
  hw->needs_bring_up = [&servos] { return servos.off.load(); };
  hw->bring_up = [&servos](const std::function<bool()>&) {
    ++servos.bring_ups;
    servos.off = false;
    return bc::Status{};
  };
  hw->park_text = "base 1500 us, shoulder 1900 us";
  RigOptions options;
  options.db_path = db;
  options.hardware = std::move(hw);
  return options;
}

std::string TempDbPath(const char* tag) {
  const std::string db =
      (std::filesystem::temp_directory_path() /
       ("bc-rig-home-" + std::string(tag) + "-" + std::to_string(::getpid()) + ".db"))
          .string();
  std::filesystem::remove(db);
  return db;
}

void RemoveDb(const std::string& db) {
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);
}

/// Polls `done` every 50 ms until it holds (up to 5 s).
template <typename Pred>
void WaitFor(Pred done) {
  for (int i = 0; i < 100 && !done(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

TEST(RigHome, UnpoweredServosComeUpOnlyOnTheOperatorsAnswerAndHomingSaysWhereItGot) {
  const std::string db = TempDbPath("rig");
  Servos servos;
  mock::MockArm* arm = nullptr;
  {
    RigWorker rig(HardwareOptions(db, servos, arm));
    ASSERT_TRUE(rig.NeedsBringUp());
    const std::string q = rig.BringUpQuestion();
    EXPECT_NE(q.find("park (base 1500 us, shoulder 1900 us)"), std::string::npos) << q;
    EXPECT_NE(q.find("shoulder last? y/n"), std::string::npos) << q;
    // Home, however often (a held key repeats it), is no answer.
    for (int i = 0; i < 3; ++i) {
      const bc::Status home = rig.Home();
      ASSERT_FALSE(home);
      EXPECT_EQ(home.code(), StatusCode::kInactive);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    EXPECT_EQ(servos.bring_ups.load(), 0);
    EXPECT_EQ(arm->write_count(), 0);

    ASSERT_TRUE(rig.ConfirmBringUp());
    WaitFor([&] { return !rig.Status().notice.empty(); });  // the job has said something
    const std::string notice = rig.Status().notice;
    EXPECT_EQ(servos.bring_ups.load(), 1);
    EXPECT_EQ(notice.rfind("home: at the start pose", 0), 0u) << notice;
    EXPECT_TRUE(rig.Status().fault.empty()) << rig.Status().fault;
  }
  RemoveDb(db);
}

ConsoleOptions HardwareConsole(const std::string& db, Servos& servos, mock::MockArm*& raw) {
  RigOptions rig = HardwareOptions(db, servos, raw);
  ConsoleOptions o;
  o.db_path = db;
  o.hardware = std::move(rig.hardware);
  return o;
}

TEST(ConsoleHome, ASecondHomeOrAnyOtherKeyIsNoAnswerOnlyYBringsTheServosUp) {
  const std::string db = TempDbPath("keys");
  Servos servos;
  mock::MockArm* arm = nullptr;
  {
    ConsoleApp app(HardwareConsole(db, servos, arm));
    app.HandleKey('h');
    const std::string q = app.snapshot().question.text;
    EXPECT_NE(q.find("? y/n"), std::string::npos) << q;
    EXPECT_EQ(app.snapshot().notice, "");  // the question is on the modal line only
    EXPECT_TRUE(app.TakeTypeaheadDrop());  // keys typed before it showed are dropped
    app.HandleKey('h');                    // a repeated Home cancels, moves nothing
    EXPECT_FALSE(app.snapshot().question.open());
    EXPECT_EQ(app.snapshot().notice, "bring-up cancelled: nothing moved");
    app.HandleKey('h');
    app.HandleKey(' ');  // the stop answers no question and cancels it
    EXPECT_FALSE(app.snapshot().question.open());
    app.HandleKey('y');  // "y" now is no answer to anything that moves
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    EXPECT_EQ(servos.bring_ups.load(), 0);
    EXPECT_EQ(arm->write_count(), 0);

    app.HandleKey('R');  // release the stop, then ask and answer
    app.HandleKey('y');
    app.Refresh();
    ASSERT_FALSE(app.snapshot().estopped);
    app.HandleKey('h');
    ASSERT_EQ(app.snapshot().question.kind, Question::Kind::kBringUp);
    app.HandleKey('y');
    WaitFor([&] { return servos.bring_ups.load() > 0; });
    EXPECT_EQ(servos.bring_ups.load(), 1);
    app.Shutdown();
  }
  RemoveDb(db);
}

}  // namespace
}  // namespace bc::app::console
