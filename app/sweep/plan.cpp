#include "app/sweep/plan.hpp"

#include <algorithm>

#include "app/common/error.hpp"
#include "app/services/benches.hpp"
#include "app/services/provenance.hpp"
#include "app/services/recording.hpp"
#include "app/services/rehearsal.hpp"
#include "engine/recorder.hpp"

namespace bc::app {
namespace {

constexpr std::uint64_t kTrialSalt = 0x5452494131ull;  // scene seeds of the trials
constexpr std::uint64_t kPoolSalt = 0x504f4f4cull;     // seeds of new pool demos

/// Fixes the experiment's demo pool: reuses the store's complete sim demos at
/// the demonstrated placements on the experiment's bench, balanced, and
/// records the missing ones there, by the experiment's operator (a stored
/// demo counts only if that operator recorded it). A demo that names no
/// bench ran on the randomised scenes (as BenchOfModel reads it).
std::vector<std::int64_t> BuildPool(db::Store& store, const ExperimentConfig& c,
                                    const std::atomic<bool>* stop) {
  const sim::Bench& bench = c.bench;
  const std::string randomised = sim::Bench::Randomised().Id();
  const int want_each = c.pool / 2;
  std::vector<std::int64_t> left, right;
  for (const DemoInfo& d : store.ListDemos()) {
    if (d.status != DemoStatus::kComplete || d.driver != c.driver) continue;
    // An imported demo may say driver sim, but no command here records it
    // again: a pool of recorded demos is what the card's command rebuilds.
    if (d.imported) continue;
    if (d.excluded) continue;  // the operator took it out, with a reason
    if ((d.bench.empty() ? randomised : d.bench) != bench.Id()) continue;  // never mix benches
    if (sim::SimOperatorOfDemo(d) != c.sim_operator) continue;             // nor operators
    if (d.offset <= -1.0 && static_cast<int>(left.size()) < want_each) left.push_back(d.id);
    if (d.offset >= 1.0 && static_cast<int>(right.size()) < c.pool - want_each) {
      right.push_back(d.id);
    }
  }
  const std::uint64_t base = DeriveSeed(c.pool_seed ^ kPoolSalt, store.ListDemos().size());
  auto top_up = [&](std::vector<std::int64_t>& ids, int want, double offset, std::uint64_t salt) {
    // A scripted demo that ends cut short is not usable; record until enough are complete.
    for (int attempt = 0; static_cast<int>(ids.size()) < want && attempt < 3; ++attempt) {
      const int missing = want - static_cast<int>(ids.size());
      const std::uint64_t seed = DeriveSeed(base, salt + attempt);
      const auto demos =
          c.rig != nullptr
              ? CollectRehearsalDemos(store, *c.rig, missing, PlacementPlan::At(offset), seed, {},
                                      stop, bench, c.sim_operator, {})
              : CollectSimDemos(store, missing, PlacementPlan::At(offset), seed, {}, stop, bench,
                                /*camera_latency_ms=*/0, c.sim_operator);
      for (const DemoInfo& d : demos) {
        if (d.status == DemoStatus::kComplete) ids.push_back(d.id);
      }
      if (stop != nullptr && stop->load()) return;
    }
  };
  top_up(left, want_each, -1.0, 1);
  top_up(right, c.pool - want_each, 1.0, 2);
  std::vector<std::int64_t> pool = left;
  pool.insert(pool.end(), right.begin(), right.end());
  std::sort(pool.begin(), pool.end());
  return pool;
}

/// An experiment started before cells were stored (schema 1) gets its cells
/// now; each adopts the oldest model already trained for it, so a resume
/// keeps finished work and a cell trained twice by the old code counts once.
void AdoptCells(db::Store& store, const ExperimentConfig& c, std::int64_t experiment_id) {
  std::vector<db::ExperimentCell> cells = PlanCells(c);
  for (const ModelRecord& m : store.ListModels()) {  // by id: the oldest first
    if (m.experiment_id != experiment_id) continue;
    for (db::ExperimentCell& cell : cells) {
      if (!cell.model_id && m.rep == cell.rep && m.hyper.seed == cell.seed &&
          static_cast<int>(m.train_demo_ids.size()) == cell.demo_count) {
        cell.model_id = m.id;
        break;
      }
    }
  }
  store.AddExperimentCells(experiment_id, cells);
}

}  // namespace

std::vector<TrialPlanItem> TrialPlan(const ExperimentConfig& c, std::uint64_t model_seed) {
  std::vector<TrialPlanItem> plan;
  const std::uint64_t base = DeriveSeed(c.pool_seed ^ kTrialSalt, model_seed);
  for (int k = 0; k < c.trials; ++k) {
    plan.push_back({k % 2 == 0 ? -1.0 : 1.0, DeriveSeed(base, static_cast<std::uint64_t>(k))});
  }
  for (std::size_t j = 0; j < c.offsets.size(); ++j) {
    for (int g = 0; g < c.gen_trials; ++g) {
      plan.push_back({c.offsets[j], DeriveSeed(base, 100000 + 1000 * j + g)});
    }
  }
  return plan;
}

/// The sweep's plan: one cell per (seed, demo count, representation), in
/// that nesting order, numbered from 1.
std::vector<db::ExperimentCell> PlanCells(const ExperimentConfig& c) {
  std::vector<db::ExperimentCell> cells;
  for (std::uint64_t seed : c.seeds) {
    for (int count : c.counts) {
      for (ActionRep rep : c.reps) {
        db::ExperimentCell& cell = cells.emplace_back();
        cell.number = static_cast<int>(cells.size());
        cell.demo_count = count;
        cell.rep = rep;
        cell.seed = seed;
      }
    }
  }
  return cells;
}

ExperimentRecord PlanExperiment(db::Store& store, ExperimentConfig& config,
                                const std::function<void()>& on_pool,
                                const std::atomic<bool>* stop) {
  config.Validate();
  if (on_pool) on_pool();
  config.demo_ids = BuildPool(store, config, stop);
  if (static_cast<int>(config.demo_ids.size()) < config.pool) {
    throw CliError("could not record a full demo pool (" + std::to_string(config.demo_ids.size()) +
                   " of " + std::to_string(config.pool) + " complete demos)");
  }
  ExperimentRecord record;
  record.name = "sim sweep";
  record.config_json = config.ToJson();
  record.status = "running";
  record.created_ms = UnixMsNow();
  record.id = store.CreateExperiment(record, PlanCells(config));
  return record;
}

ExperimentRecord OpenExperiment(db::Store& store, std::int64_t id, ExperimentConfig& config) {
  ExperimentRecord record = store.GetExperiment(id);
  config = ExperimentConfig::FromJson(record.config_json);
  if (record.status == "stopped") {  // a fault ended the last run; this one goes on
    record.status = "running";
    store.UpdateExperiment(record);
  }
  if (store.ListExperimentCells(record.id).empty()) AdoptCells(store, config, record.id);
  return record;
}

}  // namespace bc::app
