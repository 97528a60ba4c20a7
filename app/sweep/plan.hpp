#pragma once
// An experiment's plan: its demo pool, its cells (one per seed, demo count
// and representation) and the trial scenes every cell's model faces. Made
// once, when the experiment is created (`experiment` or `experiment plan`);
// the cells are then worked on in place or by cluster workers.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "app/sweep/experiment.hpp"
#include "db/store.hpp"

namespace bc::app {

/// Trial scenes of a cell: the same for every cell of one model seed, so
/// delta and position models (and every demo count) face the same plants.
struct TrialPlanItem {
  double offset;
  std::uint64_t seed;
};
std::vector<TrialPlanItem> TrialPlan(const ExperimentConfig& c, std::uint64_t model_seed);

/// One cell per (seed, demo count, representation), in that nesting order,
/// numbered from 1.
std::vector<db::ExperimentCell> PlanCells(const ExperimentConfig& c);

/// Creates an experiment: checks `config` (CliError before anything is
/// stored), fixes its pool (reusing the store's complete sim demos of its
/// bench, recording the missing ones; `on_pool` is called first), then
/// stores the experiment and its cells, pending. `config` gets the pool.
ExperimentRecord PlanExperiment(db::Store& store, ExperimentConfig& config,
                                const std::function<void()>& on_pool,
                                const std::atomic<bool>* stop);

/// A stored experiment and its settings. One stored before cells existed
/// gets its cells now, each adopting the model already trained for it.
ExperimentRecord OpenExperiment(db::Store& store, std::int64_t id, ExperimentConfig& config);

}  // namespace bc::app
