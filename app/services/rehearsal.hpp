#pragma once
// `--arm rehearsal` on the command line: the rig opened from its flags, the
// arm brought up and homed through the real SSC-32U driver, recovery after a
// wire fault, and demos and trials recorded through it on the wall clock
// (drivers/rehearsal/rig.hpp). Errors a user can fix throw CliError.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/common/inputs.hpp"
#include "app/services/recording.hpp"
#include "app/services/trials.hpp"
#include "db/store.hpp"
#include "drivers/rehearsal/rig.hpp"

namespace bc::app {

/// The driver name rehearsal demos and trials store.
inline constexpr const char* kRehearsalDriver = "rehearsal";

struct RehearsalFlags {
  int baud = 9600;
  std::vector<std::string> wire_faults;  ///< wire_fault.hpp specs
  std::string calibration;               ///< the driver's file; empty: the servos' own
  int camera_latency_ms = 0;
  /// The driver's wait after each servo's first move (the real arm's 1 s;
  /// tests shorten it).
  std::chrono::milliseconds bring_up_pause{1000};
};

/// Opens the rig: the board on its pty and, when `connect`, the rig's own
/// driver connected to it. CliError on a bad flag or a rig that does not come up.
std::unique_ptr<rehearsal::RehearsalRig> OpenRehearsal(const RehearsalFlags& flags,
                                                       bool connect = true);

/// What the arm went through, one line each, for the command's output.
using RigLog = std::function<void(const std::string&)>;

/// Makes the arm ready for an episode: the servos brought up from the park
/// pose if any has no pulse (as after power-up or a brown-out; the simulated
/// operator has put the arm there and confirmed), then homed to the start
/// pose (or `goal`) through the driver. Reconnects first when the port was
/// dropped (the adapter given `reconnect_s` to come back).
Status ReadyArm(rehearsal::RehearsalRig& rig, const std::atomic<bool>* stop, const RigLog& log,
                double reconnect_s = 15.0, const Joints& goal = sim::kStartPose);

/// Records `count` demos through the rig on the wall clock, driven by the
/// simulated operator `op`: each in a new scene (placement and seed as
/// CollectSimDemos), each after ReadyArm. A demo a wire fault cuts short is
/// kept, marked with its fault, and the arm is made ready again for the
/// next; when it cannot be, the demos so far are returned and `*failed` says why.
std::vector<DemoInfo> CollectRehearsalDemos(
    db::Store& store, rehearsal::RehearsalRig& rig, int count, const PlacementPlan& plan,
    std::uint64_t seed, const std::function<void(const CollectProgress&)>& progress,
    const std::atomic<bool>* stop, const sim::Bench& bench, sim::SimOperator op, const RigLog& log,
    std::string* failed = nullptr);

/// One closed-loop trial through the rig on the wall clock, scored
/// automatically from the simulator's ground truth, after ReadyArm. A trial
/// the arm could not be made ready for is not stored (its status says why).
TrialResult RunRehearsalTrialAndStore(db::Store& store, rehearsal::RehearsalRig& rig,
                                      const ModelRecord& model, const SimTrialRequest& request,
                                      const RigLog& log, const std::atomic<bool>* abort = nullptr);

}  // namespace bc::app
