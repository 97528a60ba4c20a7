#pragma once
// The sweep's own cost model (bcstation bench --only sweep).
#include <nlohmann/json.hpp>
#include <string>

namespace bc::app {

/// Runs a small real sweep (counts 2 and 8, both representations, a pool of
/// 12 demos, a few trials) with `jobs` jobs into a fresh store in `dir` with
/// the cost meter on (app/cost_meter.hpp), and reports where its time went:
/// pool recording, training (ms per trained and per evaluated window, fitted
/// over its models), trials (rendering, policy, store, the simulated arm).
/// From those rates it models the default sweep: windows trained, seconds
/// per cell (one job), the sweep's wall time with `jobs` jobs, and the shares
/// of training, trials, rendering and the store.
nlohmann::json BenchSweep(const std::string& dir, int jobs);

}  // namespace bc::app
