// The rehearsal rig: the real SSC-32U driver over a pty to the simulated
// board, whose servos are the simulator's arm.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "drivers/rehearsal/rig.hpp"
#include "drivers/rehearsal/wire_fault.hpp"
#include "engine/homing.hpp"

namespace bc::rehearsal {
namespace {

using namespace std::chrono_literals;

RehearsalOptions Fast(int baud = 115200) {
  RehearsalOptions o;
  o.board.baud = baud;
  o.board.servos = RehearsalServos();
  o.bring_up_pause = 50ms;
  return o;
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

TEST(WireFault, ParsesEachKindAndRefusesWhatIsNotOne) {
  std::string why;
  EXPECT_EQ(ParseWireFault("lost-reply@2", why), (WireFault{WireFaultKind::kLostReply, 2.0, 0.0}));
  EXPECT_EQ(ParseWireFault("garbled@0.5", why), (WireFault{WireFaultKind::kGarbled, 0.5, 0.0}));
  EXPECT_EQ(ParseWireFault("unplug@3", why), (WireFault{WireFaultKind::kUnplug, 3.0, 2.0}));
  EXPECT_EQ(ParseWireFault("unplug@3+1.5", why), (WireFault{WireFaultKind::kUnplug, 3.0, 1.5}));
  EXPECT_EQ(ParseWireFault("brownout@1", why), (WireFault{WireFaultKind::kBrownOut, 1.0, 0.5}));
  EXPECT_EQ(ToString(*ParseWireFault("unplug@3+1.5", why)), "unplug@3+1.5");
  for (const char* bad : {"lost-reply", "fire@2", "unplug@-1", "unplug@x", "garbled@1+2",
                          "unplug@1+0", "brownout@nan", "lost-reply@1e9"}) {
    why.clear();
    EXPECT_FALSE(ParseWireFault(bad, why)) << bad;
    EXPECT_FALSE(why.empty()) << bad;
    EXPECT_EQ(why.find('\n'), std::string::npos) << bad;
  }
}

TEST(RehearsalRig, TheRealDriverBringsTheServosUpAndDrivesTheSimulatedArm) {
  RehearsalRig rig(Fast());
  ssc32::Ssc32Arm& arm = *rig.driver();
  EXPECT_EQ(arm.firmware(), kBoardVersion);
  EXPECT_TRUE(arm.NeedsBringUp()) << "the board powers up with every channel off";
  Joints q{};
  EXPECT_FALSE(arm.Read(q)) << "a read before bring-up is a fault, as on the real board";
  ASSERT_TRUE(arm.BringUp());
  ASSERT_FALSE(arm.NeedsBringUp());
  // The arm rests at the park pose (the simulator's start pose).
  ASSERT_TRUE(arm.Read(q));
  for (int j = 0; j < kJointCount; ++j) EXPECT_NEAR(q[j], sim::kStartPose[j], 0.01) << j;
  Joints goal = sim::kStartPose;
  goal[kBase] = 0.3;
  goal[2] = -0.1;
  WallClock clock;
  const HomeResult h = DriveTo(arm, clock, goal, 40);
  ASSERT_TRUE(h.status) << h.status.what();
  EXPECT_LE(h.worst_rad, kArrivedRad);
  std::this_thread::sleep_for(400ms);  // the horns settle behind the pulses
  const Joints horns = rig.Horns();
  EXPECT_NEAR(horns[kBase], 0.3, 0.02);
  EXPECT_NEAR(horns[2], -0.1, 0.02);
  // The board saw the driver's own lines: a timed group move of six channels.
  bool saw_group_move = false;
  for (const std::string& l : rig.board().Lines()) {
    saw_group_move |= l.rfind("#0P", 0) == 0 && l.find("#5P") != std::string::npos &&
                      l.find('T') != std::string::npos;
  }
  EXPECT_TRUE(saw_group_move);
}

TEST(RehearsalRig, RepliesTakeTheirBytesWireTimeAtTheBaudRate) {
  // QP of six channels: 24 bytes out and 6 back, 10 bits each. At 9600
  // baud that is 31 ms however fast the machine is; at 115200, 2.6 ms.
  RehearsalRig slow(Fast(9600));
  ASSERT_TRUE(slow.driver()->BringUp());
  ssc32::Pulses p{};
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(slow.driver()->ReadPulses(p));
  EXPECT_GE(Seconds(std::chrono::steady_clock::now() - t0), 0.030);
}

TEST(RehearsalRig, TheStopHoldsTheServosWhereTheyAre) {
  RehearsalRig rig(Fast());
  ssc32::Ssc32Arm& arm = *rig.driver();
  ASSERT_TRUE(arm.BringUp());
  Joints q{};
  ASSERT_TRUE(arm.Read(q));
  Joints t = q;
  t[kBase] += 0.05;
  ASSERT_TRUE(arm.Write(t));
  std::this_thread::sleep_for(30ms);  // a third of the way through the 100 ms move
  ASSERT_TRUE(arm.EmergencyStop());
  std::this_thread::sleep_for(20ms);  // the hold's line on the wire (its pulse is QP's, refined)
  const int held = rig.board().Pulse(0);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(rig.board().Pulse(0), held) << "the stopped channel does not finish its move";
  EXPECT_LT(held, rig.options().board.servos.AngleToPulse(kBase, t[kBase]));
}

TEST(RehearsalRig, APlacedSceneLeavesTheServosWhereTheyAre) {
  RehearsalRig rig(Fast());
  ASSERT_TRUE(rig.driver()->BringUp());
  const Joints before = rig.Horns();
  rig.PlaceScene(1.0, 7, sim::Bench::FromSeed(1));
  EXPECT_EQ(rig.offset(), 1.0);
  const Joints after = rig.Horns();
  for (int j = 0; j < kJointCount; ++j) EXPECT_NEAR(after[j], before[j], 1e-9) << j;
  Joints q{};
  EXPECT_TRUE(rig.driver()->Read(q)) << "the board still drives the new scene's servos";
}

/// The driver, brought up, reading at 10 Hz until a read fails or `s` pass.
Status ReadUntilFault(ssc32::Ssc32Arm& arm, double s) {
  Joints q{};
  WallClock clock;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while (std::chrono::steady_clock::now() < end) {
    clock.WaitNextTick();
    if (Status st = arm.Read(q); !st) return st;
    if (Status st = arm.Write(q); !st) return st;
  }
  return Status::Ok();
}

/// A rig whose wire breaks as `fault` says, its servos brought up.
std::unique_ptr<RehearsalRig> BroughtUp(const WireFault& fault) {
  RehearsalOptions o = Fast();
  o.board.faults = {fault};
  auto rig = std::make_unique<RehearsalRig>(o);
  EXPECT_TRUE(rig->driver()->BringUp());
  return rig;
}

TEST(RehearsalRigFaults, ALostReplyIsATimeoutAndTheNextQueryIsAnsweredAgain) {
  const auto rig = BroughtUp({WireFaultKind::kLostReply, 0.3, 0.0});
  ssc32::Ssc32Arm& arm = *rig->driver();
  const Status s = ReadUntilFault(arm, 3.0);
  EXPECT_EQ(s.code(), StatusCode::kTimeout) << s.what();
  EXPECT_NE(s.what().find("no reply"), std::string::npos) << s.what();
  Joints q{};
  EXPECT_TRUE(arm.Read(q)) << "the board answers the next query";
  ASSERT_EQ(rig->board().Events().size(), 1u);
  EXPECT_NE(rig->board().Events()[0].find("lost the reply"), std::string::npos);
}

TEST(RehearsalRigFaults, AGarbledReplyIsRefusedAsGarbled) {
  const auto rig = BroughtUp({WireFaultKind::kGarbled, 0.3, 0.0});
  ssc32::Ssc32Arm& arm = *rig->driver();
  const Status s = ReadUntilFault(arm, 3.0);
  EXPECT_EQ(s.code(), StatusCode::kGarbled) << s.what();
  Joints q{};
  EXPECT_TRUE(arm.Read(q)) << "the next reply is clean";
}

TEST(RehearsalRigFaults, AnUnpluggedAdapterDropsThePortAndAReconnectFindsItBack) {
  const auto rig = BroughtUp({WireFaultKind::kUnplug, 0.3, 0.5});
  ssc32::Ssc32Arm& arm = *rig->driver();
  Joints before{};
  ASSERT_TRUE(arm.Read(before));
  const Status s = ReadUntilFault(arm, 3.0);
  EXPECT_EQ(s.code(), StatusCode::kDisconnected) << s.what();
  EXPECT_FALSE(arm.Reconnect()) << "the adapter is still away";
  std::this_thread::sleep_for(700ms);
  ASSERT_TRUE(arm.Reconnect());
  EXPECT_FALSE(arm.NeedsBringUp()) << "the board kept its pulses: the servos are still driven";
  Joints q{};
  EXPECT_TRUE(arm.Read(q));
}

TEST(RehearsalRigFaults, ABrownOutStopsEveryPulseAndTheArmNeedsBringingUpAgain) {
  const auto rig = BroughtUp({WireFaultKind::kBrownOut, 0.3, 0.3});
  ssc32::Ssc32Arm& arm = *rig->driver();
  const Status s = ReadUntilFault(arm, 3.0);
  EXPECT_FALSE(s) << "a reset board is noticed";
  for (int ch = 0; ch < kJointCount; ++ch) EXPECT_EQ(rig->board().Pulse(ch), 0) << ch;
  std::this_thread::sleep_for(400ms);  // the board answers again
  ssc32::Pulses p{};
  // The driver notices the pulses it was sending are gone, says so once, and
  // counts the servos as not driven: no timed move can become a first move.
  const Status lost = arm.ReadPulses(p);
  EXPECT_FALSE(lost);
  EXPECT_NE(lost.what().find("reset"), std::string::npos) << lost.what();
  EXPECT_TRUE(arm.NeedsBringUp());
  EXPECT_FALSE(arm.Write(sim::kStartPose)) << "refused until brought up";
  ASSERT_TRUE(arm.ReadPulses(p));
  for (int ch = 0; ch < kJointCount; ++ch) EXPECT_EQ(p[ch], 0) << ch;
  Joints q{};
  EXPECT_FALSE(arm.Read(q)) << "not driven: BringUp first";
  // The operator puts the limp arm at its park pose before bringing it up.
  ASSERT_TRUE(rig->RestLimpArmAtPark());
  const Joints horns = rig->Horns();
  for (int j = 0; j < kJointCount; ++j) EXPECT_NEAR(horns[j], sim::kStartPose[j], 1e-9) << j;
  ASSERT_TRUE(arm.BringUp());
  EXPECT_TRUE(arm.Read(q));
  EXPECT_FALSE(rig->RestLimpArmAtPark()) << "a driven arm is not moved by hand";
}

}  // namespace
}  // namespace bc::rehearsal
