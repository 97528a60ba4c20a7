#pragma once
// `bcstation demos replay ID --arm sim|rehearsal|ssc32` and the console's
// replay on Collect: a stored demo's joint trajectory sent back at 10 Hz
// through the SafetyClamp with the stop live (engine/replay.hpp), recorded
// as a replay linked to the demo, and compared with it. Errors a user can
// fix throw CliError; nothing is stored by a call that throws first.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "app/services/rehearsal.hpp"
#include "db/store.hpp"
#include "engine/replay.hpp"

namespace bc::app {

struct ReplayReport {
  ReplayInfo info;
  ReplayComparison compare;
  /// The simulator's: where the plant is in the image when the replay ended,
  /// and at the demo's last pose in the same scene (rehearsal and sim only).
  std::optional<GroundTruth> end, demo_end;
};

/// The replay's report as JSON (stored with it) and as text for a terminal.
std::string ReplayReportJson(const ReplayReport& r);
std::string RenderReplayReport(const ReplayReport& r);

/// A stored demo with what a replay needs of it, loaded once.
struct ReplayableDemo {
  DemoInfo demo;
  std::vector<FrameRecord> frames;
  sim::Bench bench;  ///< the bench it ran on (the randomised scenes for one that names none)
};

/// Loads demo `demo_id` for a replay. Refuses (CliError) one that cannot be
/// replayed: no frames, or a frame whose joints are not finite.
ReplayableDemo LoadReplayable(const db::Store& store, std::int64_t demo_id);

/// In the simulator on a virtual clock: the demo's own scene (placement,
/// bench, seed, camera latency), or with `seed` a fresh draw of it.
ReplayReport ReplayInSim(db::Store& store, const ReplayableDemo& d,
                         std::optional<std::uint64_t> seed = std::nullopt,
                         const std::atomic<bool>* stop = nullptr);

/// Through the rehearsal rig on the wall clock: the scene placed as the
/// demo's (or drawn with `seed`), the arm made ready and driven to the
/// demo's start pose through the driver, then replayed.
ReplayReport ReplayInRehearsal(db::Store& store, rehearsal::RehearsalRig& rig,
                               const ReplayableDemo& d, std::optional<std::uint64_t> seed,
                               const RigLog& log, const std::atomic<bool>* stop = nullptr);

/// On any arm and camera on the wall clock (the real arm: its servos must
/// already be driven), from the demo's start pose, reached first through the
/// SafetyClamp. `driver` and `config` are stored with the replay; `truth`
/// (may be empty) is the simulator's ground truth. `on_tick` may be empty.
ReplayReport ReplayOnArm(db::Store& store, const ReplayableDemo& d, Arm& arm, Camera& camera,
                         const std::string& driver, const std::string& config,
                         const std::function<std::optional<GroundTruth>()>& truth,
                         const std::atomic<bool>* stop = nullptr,
                         const std::function<void(const ReplayTick&)>& on_tick = {});

}  // namespace bc::app
