#pragma once
// One claimed cell of an experiment: its model (stored already, or trained
// now and stored under the claim), then the trials not finished yet, then
// done. The same code runs a cell in place (`experiment`) and in a cluster
// worker's shard (`experiment work`).
#include <atomic>
#include <cstdint>
#include <functional>

#include "app/sweep/experiment.hpp"
#include "app/sweep/progress.hpp"
#include "db/cell_claim.hpp"
#include "db/store.hpp"

namespace bc::app {

enum class CellEnd { kDone, kStopped, kLost };

/// True once `stop` (may be null) is set.
inline bool Stopped(const std::atomic<bool>* stop) { return stop != nullptr && stop->load(); }

/// Another hold on the cell besides the store's claim (a worker's claim in
/// the shared claims folder): renewed with it (`force`: now, else when due);
/// false when it was taken over.
using ExtraHold = std::function<bool(bool force)>;

/// Trains on `demos` (the pool's frames) and stores the model and trials in
/// `out`, which holds the claim; `demos` and `out` may be one store. kLost:
/// the claim was taken over, its new holder finishes the cell.
CellEnd RunCell(const db::Store& demos, db::Store& out, const ExperimentConfig& config,
                std::int64_t experiment_id, db::CellClaim& claim, ProgressView& view,
                ExperimentOutcome& outcome, const std::atomic<bool>* stop,
                const ExtraHold& hold = {}, int train_threads = 2);

}  // namespace bc::app
