#include "app/experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "app/cli.hpp"
#include "app/progress.hpp"
#include "app/services.hpp"
#include "engine/recorder.hpp"

namespace bc::app {
namespace {

constexpr std::uint64_t kTrialSalt = 0x5452494131ull;  // scene seeds of the trials
constexpr std::uint64_t kPoolSalt = 0x504f4f4cull;     // seeds of new pool demos
constexpr int kApproxWindowsPerDemo = 45;              // for the ETA only

bool Finished(const TrialInfo& t) {
  return t.outcome != TrialOutcome::kRunning && t.reason != FailureReason::kAborted;
}

struct Cell {
  std::uint64_t seed = 0;
  int count = 0;
  ActionRep rep = ActionRep::kDelta;
};

/// Work units for the ETA: Adam steps of training plus trials (a trial of 100
/// policy steps costs about what one training step does).
double TrainUnits(const ExperimentConfig& c, int count) {
  const double steps_per_epoch = std::ceil(count * kApproxWindowsPerDemo / 32.0);
  return std::max<double>(c.min_steps, c.epochs * steps_per_epoch);
}
double TrialUnits(const ExperimentConfig& c) {
  return c.trials + static_cast<double>(c.offsets.size()) * c.gen_trials;
}

/// Trial scenes of a cell: the same for every cell, so delta and position
/// models (and every demo count) face the same plants.
struct TrialPlanItem {
  double offset;
  std::uint64_t seed;
};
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

/// Fixes the experiment's demo pool: reuses the store's complete sim demos at
/// the demonstrated placements, balanced, and records the missing ones.
std::vector<std::int64_t> BuildPool(db::Store& store, const ExperimentConfig& c,
                                    const std::atomic<bool>* stop) {
  const int want_each = c.pool / 2;
  std::vector<std::int64_t> left, right;
  for (const DemoInfo& d : store.ListDemos()) {
    if (d.status != DemoStatus::kComplete || d.driver != "sim") continue;
    if (d.offset <= -1.0 && static_cast<int>(left.size()) < want_each) left.push_back(d.id);
    if (d.offset >= 1.0 && static_cast<int>(right.size()) < c.pool - want_each) {
      right.push_back(d.id);
    }
  }
  const std::uint64_t base = DeriveSeed(c.pool_seed ^ kPoolSalt, store.ListDemos().size());
  auto top_up = [&](std::vector<std::int64_t>& ids, int want, const char* placement,
                    std::uint64_t salt) {
    // A scripted demo that ends cut short is not usable; record until enough are complete.
    for (int attempt = 0; static_cast<int>(ids.size()) < want && attempt < 3; ++attempt) {
      const int missing = want - static_cast<int>(ids.size());
      const auto demos = CollectSimDemos(store, missing, PlacementPlan(placement),
                                         DeriveSeed(base, salt + attempt), {}, stop);
      for (const DemoInfo& d : demos) {
        if (d.status == DemoStatus::kComplete) ids.push_back(d.id);
      }
      if (stop != nullptr && stop->load()) return;
    }
  };
  top_up(left, want_each, "left", 1);
  top_up(right, c.pool - want_each, "right", 2);
  std::vector<std::int64_t> pool = left;
  pool.insert(pool.end(), right.begin(), right.end());
  std::sort(pool.begin(), pool.end());
  return pool;
}

}  // namespace

ExperimentConfig ExperimentConfig::Quick() {
  ExperimentConfig c;
  c.counts = {2, 4};
  c.trials = 2;
  c.offsets = {0.5};
  c.gen_trials = 1;
  c.pool = 12;
  c.epochs = 5;
  c.min_steps = 100;
  return c;
}

std::string ExperimentConfig::ToJson() const {
  nlohmann::json j;
  j["counts"] = counts;
  std::vector<std::string> rep_names;
  for (ActionRep r : reps) rep_names.emplace_back(ToString(r));
  j["reps"] = rep_names;
  j["seeds"] = seeds;
  j["trials"] = trials;
  j["offsets"] = offsets;
  j["gen_trials"] = gen_trials;
  j["pool"] = pool;
  j["pool_seed"] = pool_seed;
  j["epochs"] = epochs;
  j["min_steps"] = min_steps;
  j["demo_ids"] = demo_ids;
  j["driver"] = "sim";
  return j.dump();
}

ExperimentConfig ExperimentConfig::FromJson(const std::string& text) {
  ExperimentConfig c;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    c.counts = j.at("counts").get<std::vector<int>>();
    c.reps.clear();
    for (const std::string& r : j.at("reps").get<std::vector<std::string>>()) {
      const auto rep = ParseActionRep(r);
      if (!rep) throw CliError("stored experiment config: unknown representation '" + r + "'");
      c.reps.push_back(*rep);
    }
    c.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    c.trials = j.at("trials").get<int>();
    c.offsets = j.at("offsets").get<std::vector<double>>();
    c.gen_trials = j.at("gen_trials").get<int>();
    c.pool = j.at("pool").get<int>();
    c.pool_seed = j.at("pool_seed").get<std::uint64_t>();
    c.epochs = j.at("epochs").get<int>();
    c.min_steps = j.at("min_steps").get<int>();
    c.demo_ids = j.at("demo_ids").get<std::vector<std::int64_t>>();
  } catch (const nlohmann::json::exception& e) {
    throw CliError(std::string("stored experiment config is malformed: ") + e.what());
  }
  c.Validate();
  return c;
}

void ExperimentConfig::Validate() const {
  if (counts.empty()) throw CliError("--counts: at least one demo count");
  for (int n : counts) {
    if (n < 1) throw CliError("--counts: demo counts must be positive");
  }
  if (reps.empty()) throw CliError("--reps: at least one of delta, position");
  if (seeds.empty()) throw CliError("--seeds: at least one seed");
  if (trials < 0 || gen_trials < 0) throw CliError("--trials must not be negative");
  for (double o : offsets) {
    if (!(o > -1.0 && o < 1.0)) {
      throw CliError("--offsets: intermediate offsets lie strictly between -1 and 1");
    }
  }
  const int max_count = *std::max_element(counts.begin(), counts.end());
  // SplitDemos keeps max(1, round(N/10)) demos each for val and test.
  const int held_out = 2 * std::max(1, static_cast<int>(std::lround(pool / 10.0)));
  if (pool - held_out < max_count) {
    throw CliError("--pool " + std::to_string(pool) + " leaves " + std::to_string(pool - held_out) +
                   " training demos, fewer than --counts " + std::to_string(max_count) + " needs");
  }
  if (epochs < 1) throw CliError("--epochs must be at least 1");
}

std::vector<TrialInfo> CountedTrials(const std::vector<TrialInfo>& trials) {
  std::map<std::tuple<std::int64_t, std::uint64_t, double>, const TrialInfo*> newest;
  for (const TrialInfo& t : trials) {
    const auto key = std::make_tuple(t.model_id, t.seed, t.offset);
    auto& slot = newest[key];
    if (slot == nullptr || t.id > slot->id) slot = &t;
  }
  std::vector<TrialInfo> out;
  for (const auto& [key, t] : newest) {
    if (t->outcome != TrialOutcome::kRunning) out.push_back(*t);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

ExperimentOutcome RunExperiment(db::Store& store, const ExperimentConfig& config_in,
                                std::optional<std::int64_t> resume_id,
                                const ExperimentProgressFn& progress,
                                const std::atomic<bool>* stop) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  ExperimentConfig config = config_in;
  ExperimentRecord record;
  if (resume_id) {
    record = store.GetExperiment(*resume_id);
    config = ExperimentConfig::FromJson(record.config_json);
  } else {
    config.Validate();
  }

  ExperimentOutcome outcome;
  ExperimentProgress p;
  auto report = [&](const std::string& phase) {
    p.phase = phase;
    p.elapsed_seconds = elapsed();
    if (progress) progress(p);
    p.message.clear();
  };

  if (!resume_id) {
    p.phase = "pool";
    report("pool");
    config.demo_ids = BuildPool(store, config, stop);
    if (static_cast<int>(config.demo_ids.size()) < config.pool) {
      throw CliError("could not record a full demo pool (" +
                     std::to_string(config.demo_ids.size()) + " of " + std::to_string(config.pool) +
                     " complete demos)");
    }
    record.name = "sim sweep";
    record.config_json = config.ToJson();
    record.status = "running";
    record.created_ms = UnixMsNow();
    record.id = store.CreateExperiment(record);
  }
  outcome.id = record.id;
  p.experiment_id = record.id;

  std::vector<Cell> cells;
  for (std::uint64_t seed : config.seeds) {
    for (int count : config.counts) {
      for (ActionRep rep : config.reps) cells.push_back({seed, count, rep});
    }
  }
  double total_units = 0.0, done_units = 0.0;
  for (const Cell& c : cells) total_units += TrainUnits(config, c.count) + TrialUnits(config);
  p.cells = static_cast<int>(cells.size());
  double work_seconds = 0.0;  // time spent on units done by this call
  double work_units = 0.0;
  auto eta = [&](double extra_done) {
    const double units = work_units + extra_done;
    if (units <= 0.0) return std::nan("");
    const double rate = (work_seconds + 1e-9) / units;
    return rate * std::max(0.0, total_units - done_units - extra_done);
  };

  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (stop != nullptr && stop->load()) break;
    const Cell& cell = cells[i];
    p.cell = static_cast<int>(i) + 1;
    p.demo_count = cell.count;
    p.rep = cell.rep;
    p.seed = cell.seed;
    p.trial = 0;
    p.trials = static_cast<int>(TrialUnits(config));

    // The cell's model: stored already, or trained now.
    std::optional<ModelRecord> model;
    for (ModelRecord& m : store.ListModels()) {
      if (m.experiment_id == record.id && m.rep == cell.rep && m.hyper.seed == cell.seed &&
          static_cast<int>(m.train_demo_ids.size()) == cell.count) {
        model = store.GetModel(m.id);
        break;
      }
    }
    const double train_units = TrainUnits(config, cell.count);
    if (!model) {
      TrainRequest req;
      req.rep = cell.rep;
      req.demos = cell.count;
      req.seed = cell.seed;
      req.split_seed = config.pool_seed;
      req.epochs = config.epochs;
      req.min_steps = config.min_steps;
      req.driver = "sim";
      req.demo_ids = config.demo_ids;
      req.experiment_id = record.id;
      const double start = elapsed();
      try {
        TrainedModel m = TrainAndStore(
            store, req,
            [&](const nn::TrainProgress& tp) {
              p.train = tp;
              const double frac =
                  (tp.epoch - 1 + static_cast<double>(tp.batch) / std::max(1, tp.batches)) /
                  std::max(1, tp.epochs);
              const double so_far = elapsed() - start;
              // Until this call has finished a unit, extrapolate from this model alone.
              if (work_units <= 0.0 && frac > 0.02) {
                p.eta_seconds =
                    so_far / (frac * train_units) * (total_units - done_units - frac * train_units);
              } else {
                p.eta_seconds = eta(frac * train_units);
              }
              report("train");
            },
            stop);
        model = std::move(m.record);
        ++outcome.models_trained;
        work_seconds += elapsed() - start;
        work_units += train_units;
      } catch (const nn::TrainingCancelled&) {
        break;
      }
    }
    done_units += train_units;

    // Its trials: run those not finished yet.
    const std::vector<TrialInfo> existing = store.ListTrials(record.id);
    const auto plan = TrialPlan(config, cell.seed);
    int successes = 0, demonstrated = 0;
    for (std::size_t k = 0; k < plan.size(); ++k) {
      if (stop != nullptr && stop->load()) break;
      p.trial = static_cast<int>(k) + 1;
      const auto done = std::find_if(existing.begin(), existing.end(), [&](const TrialInfo& t) {
        return t.model_id == model->id && t.seed == plan[k].seed && t.offset == plan[k].offset &&
               Finished(t);
      });
      TrialOutcome result;
      if (done != existing.end()) {
        result = done->outcome;
      } else {
        const double start = elapsed();
        SimTrialRequest req;
        req.model_id = model->id;
        req.offset = plan[k].offset;
        req.seed = plan[k].seed;
        req.experiment_id = record.id;
        result = RunSimTrialAndStore(store, *model, req, stop).info.outcome;
        ++outcome.trials_run;
        work_seconds += elapsed() - start;
        work_units += 1.0;
      }
      done_units += 1.0;
      if (std::abs(plan[k].offset) >= 1.0) {
        ++demonstrated;
        if (result == TrialOutcome::kSuccess) ++successes;
      }
      p.eta_seconds = eta(0.0);
      report("trials");
    }
    if (stop != nullptr && stop->load()) break;
    p.message = "count " + std::to_string(cell.count) + " " + std::string(ToString(cell.rep)) +
                " seed " + std::to_string(cell.seed) + ": model " + std::to_string(model->id) +
                "  MSE x1e-3 train " + MilliMse(model->train_mse.overall) + " test " +
                MilliMse(model->test_mse.overall) + "  success " + std::to_string(successes) + "/" +
                std::to_string(demonstrated);
    report("trials");
  }

  outcome.complete = stop == nullptr || !stop->load();
  if (outcome.complete) {
    record = store.GetExperiment(record.id);
    record.status = "complete";
    record.finished_ms = UnixMsNow();
    store.UpdateExperiment(record);
  }
  outcome.seconds = elapsed();
  p.eta_seconds = 0.0;
  report("done");
  return outcome;
}

}  // namespace bc::app
