#include "app/bench/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "app/common/cost_meter.hpp"
#include "app/services/training.hpp"
#include "app/sweep/experiment.hpp"
#include "app/sweep/progress.hpp"
#include "engine/nn/windows.hpp"

namespace bc::app {
namespace {

/// Epochs the trainer runs for `windows` training windows (engine/nn/trainer.cpp:
/// at least `epochs`, and enough for `min_steps` Adam steps of `batch` windows).
double Epochs(const ExperimentConfig& c, double windows, int batch) {
  const double steps_per_epoch = std::max(1.0, std::ceil(windows / batch));
  return std::max<double>(c.epochs, std::ceil(c.min_steps / steps_per_epoch));
}

}  // namespace

nlohmann::json BenchSweep(const std::string& dir, int jobs) {
  ExperimentConfig c = ExperimentConfig::Quick();  // a pool of 12, one offset
  c.counts = {2, 8};
  c.trials = 4;
  c.epochs = 3;
  c.min_steps = 60;
  CostMeter meter;
  SetActiveCostMeter(&meter);
  struct Off {
    ~Off() { SetActiveCostMeter(nullptr); }
  } off;
  db::Store store(dir + "/sweep.db");
  const auto t0 = std::chrono::steady_clock::now();
  const ExperimentOutcome out = RunExperiment(store, c, std::nullopt, {}, nullptr, jobs);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SetActiveCostMeter(nullptr);

  const ExperimentConfig stored =
      ExperimentConfig::FromJson(store.GetExperiment(out.id).config_json);
  double pool_windows = 0;
  for (const nn::DemoData& d : LoadDemoData(store, stored.demo_ids)) {
    pool_windows += nn::WindowCount(d);
  }
  const double windows_per_demo = pool_windows / std::max<std::size_t>(1, stored.demo_ids.size());

  // Seconds per window of the Adam steps (forward and backward) and of the
  // evaluations (forward), as the trainer measured them; each model ran on
  // one job.
  double step_s = 0, step_w = 0, eval_s = 0, eval_w = 0;
  for (const CostMeter::TrainSample& m : meter.TrainSamples()) {
    step_s += m.step_seconds;
    step_w += m.step_windows;
    eval_s += m.eval_seconds;
    eval_w += m.eval_windows;
  }
  const double a = step_s / std::max(1.0, step_w), b = eval_s / std::max(1.0, eval_w);

  const double pool_s = meter.Seconds(Cost::kPool);
  const double load_s = meter.Seconds(Cost::kTrainLoad);
  const double model_store_s = meter.Seconds(Cost::kModelStore);
  const double trial_s = meter.Seconds(Cost::kTrial);
  const double per_demo = pool_s / std::max(1, meter.demos.load());
  const double per_trial = trial_s / std::max(1, meter.trials.load());
  const double per_model_fixed = (load_s + model_store_s) / std::max(1, meter.models.load());
  // Shares inside one trial and one pool demo, as measured.
  const double trial_render = meter.Seconds(Cost::kTrialRender) / std::max(1e-9, trial_s);
  const double trial_policy = meter.Seconds(Cost::kTrialPolicy) / std::max(1e-9, trial_s);
  const double trial_store = meter.Seconds(Cost::kTrialStore) / std::max(1e-9, trial_s);
  const double pool_render = meter.Seconds(Cost::kPoolRender) / std::max(1e-9, pool_s);
  const double pool_store = meter.Seconds(Cost::kPoolStore) / std::max(1e-9, pool_s);

  // The default sweep at these rates: its cells shared by `jobs` jobs.
  const ExperimentConfig d;
  const int batch = HyperParams{}.batch;
  const int d_trials = static_cast<int>(TrialUnits(d));
  const double held_out = std::max(1L, std::lround(d.pool / 10.0)) * windows_per_demo;
  double windows = 0, train = 0, trials = 0, fixed = 0;
  nlohmann::json cells = nlohmann::json::object();
  for (int count : d.counts) {
    const double w = count * windows_per_demo;
    const double epochs = Epochs(d, w, batch);
    const double cell_train = a * epochs * w + b * (held_out * (epochs + 1) + w + held_out);
    const double cell_trials = d_trials * per_trial;
    cells[std::to_string(count)] = cell_train + cell_trials + per_model_fixed;
    const double per_count = static_cast<double>(d.reps.size() * d.seeds.size());
    windows += per_count * epochs * w;
    train += per_count * cell_train;
    trials += per_count * cell_trials;
    fixed += per_count * per_model_fixed;
  }
  const double pool = d.pool * per_demo;
  const double work = pool + train + trials + fixed;  // job-seconds
  const double rendering = trials * trial_render + pool * pool_render;
  const double storing = trials * trial_store + pool * pool_store + fixed;
  return {
      {"jobs", jobs},
      {"measured_sweep_seconds", total},
      {"measured_cells", static_cast<int>(c.counts.size() * c.reps.size())},
      {"measured_windows", meter.windows.load()},
      {"measured_train_ms_per_window", a * 1e3},
      {"measured_eval_ms_per_window", b * 1e3},
      {"measured_pool_seconds_per_demo", per_demo},
      {"measured_trial_seconds", per_trial},
      {"measured_trial_share_render", trial_render},
      {"measured_trial_share_policy", trial_policy},
      {"measured_trial_share_store", trial_store},
      {"measured_trial_share_sim", std::max(0.0, 1.0 - trial_render - trial_policy - trial_store)},
      {"pool_windows_per_demo", windows_per_demo},
      {"default_sweep_windows", windows},
      {"default_sweep_seconds", pool + (work - pool) / jobs},
      {"default_cell_seconds_by_count", cells},
      {"default_share_training", train / work},
      {"default_share_trials", trials / work},
      {"default_share_pool", pool / work},
      {"default_share_rendering", rendering / work},
      {"default_share_store", storing / work},
  };
}

}  // namespace bc::app
