#pragma once
// Recording demos, for the command line and the console: scripted-expert
// demos in the simulator on a virtual clock, or one demo with any arm, camera
// and teleop. Each takes the caller's Store (one per thread) and reports
// progress through a callback on the calling thread.
// Errors a user can fix throw CliError with one line; nothing is stored by a
// call that throws before its first write.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "app/common/inputs.hpp"
#include "db/store.hpp"
#include "drivers/sim/bench.hpp"
#include "drivers/sim/sim_operator.hpp"
#include "engine/recorder.hpp"
#include "engine/records.hpp"

namespace bc::app {

struct CollectProgress {
  int done = 0, total = 0;
  DemoInfo last;  ///< the demo just recorded
};

/// Records `count` demos in the simulator on a virtual clock, driven by `op`
/// (the human-like operator unless the scripted expert is asked for).
/// Demo i uses seed DeriveSeed(seed, i) and placement plan.OffsetFor(i), on
/// `bench` (stored, and named by every demo; bench:1 as `collect` records).
std::vector<DemoInfo> CollectSimDemos(
    db::Store& store, int count, const PlacementPlan& plan, std::uint64_t seed,
    const std::function<void(const CollectProgress&)>& progress,
    const std::atomic<bool>* stop = nullptr,
    const sim::Bench& bench = sim::Bench::FromSeed(sim::kDefaultBenchSeed),
    int camera_latency_ms = 0, sim::SimOperator op = sim::SimOperator::kHumanLike);

/// Records one demo with any arm, camera, teleop and clock (the console's
/// keyboard or gamepad on the real arm or the sim on a wall clock, the expert
/// on a virtual clock). `info` gives placement, driver, operator, seed,
/// config, notes and clock ("wall"/"virtual"; filled from `clock` when
/// empty); start pose and started_ms are filled here. Frames commit one by
/// one. On a wall clock a writer thread commits them (QueuedDemoSink), so the
/// loop never waits on another process's write lock; a crash keeps all but
/// the frames still queued (one, unless the store is held). Returns the demo
/// as finished (info.id set; frame_count: frames stored).
RecordResult RecordDemoToStore(db::Store& store, Arm& arm, Camera& camera, Teleop& teleop,
                               Clock& clock, DemoInfo info, const RecordOptions& options = {},
                               const std::atomic<bool>* stop = nullptr);

}  // namespace bc::app
