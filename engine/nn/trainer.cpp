#include "engine/nn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "engine/nn/adam.hpp"
#include "engine/nn/batch_trainer.hpp"
#include "engine/nn/metrics.hpp"
#include "engine/nn/network.hpp"
#include "engine/nn/rng.hpp"

namespace bc::nn {

namespace {

constexpr int kIidChunkWindows = 4;

void CheckDemos(const std::vector<const DemoData*>& demos, const char* part) {
  if (demos.empty()) throw std::invalid_argument(std::string("the ") + part + " split is empty");
  for (const DemoData* d : demos) {
    if (d->frames.size() < 2 || d->frames.size() != d->joints.size()) {
      throw std::invalid_argument(
          "demo " + std::to_string(d->id) + " has " + std::to_string(d->frames.size()) +
          " frames and " + std::to_string(d->joints.size()) + " joint rows (need >= 2, equal)");
    }
  }
}

std::vector<std::int64_t> Ids(const std::vector<const DemoData*>& demos) {
  std::vector<std::int64_t> ids;
  for (const DemoData* d : demos) ids.push_back(d->id);
  return ids;
}

// One epoch's batches: each batch is a list of chunks (window lists).
using Batch = std::vector<std::vector<WindowRef>>;

std::vector<Batch> PlanEpoch(const std::vector<const DemoData*>& demos, const TrainOptions& o,
                             Rng& rng) {
  std::vector<Batch> batches;
  if (o.mode == BatchMode::kFrameSharing) {
    const int run = (o.hyper.batch + o.runs_per_batch - 1) / o.runs_per_batch;
    std::vector<std::vector<WindowRef>> runs;
    for (int d = 0; d < static_cast<int>(demos.size()); ++d) {
      const int count = WindowCount(*demos[d]);
      for (int s = -static_cast<int>(rng.Below(run)); s < count; s += run) {
        std::vector<WindowRef> r;
        for (int t = std::max(0, s); t < std::min(count, s + run); ++t) r.push_back({d, t});
        if (!r.empty()) runs.push_back(std::move(r));
      }
    }
    rng.Shuffle(runs);
    for (std::size_t i = 0; i < runs.size(); i += o.runs_per_batch) {
      batches.emplace_back(runs.begin() + i,
                           runs.begin() + std::min(runs.size(), i + o.runs_per_batch));
    }
  } else {
    std::vector<WindowRef> all;
    for (int d = 0; d < static_cast<int>(demos.size()); ++d)
      for (int t = 0; t < WindowCount(*demos[d]); ++t) all.push_back({d, t});
    rng.Shuffle(all);
    for (std::size_t i = 0; i < all.size(); i += o.hyper.batch) {
      Batch b;
      const std::size_t end = std::min(all.size(), i + o.hyper.batch);
      for (std::size_t k = i; k < end; k += kIidChunkWindows)
        b.emplace_back(all.begin() + k, all.begin() + std::min(end, k + kIidChunkWindows));
      batches.push_back(std::move(b));
    }
  }
  return batches;
}

long Windows(std::span<const DemoData* const> demos) {
  long n = 0;
  for (const DemoData* d : demos) n += WindowCount(*d);
  return n;
}

}  // namespace

ModelRecord Train(const TrainSet& data, const TrainOptions& o, const ProgressFn& progress,
                  const std::atomic<bool>* cancel, TrainStats* stats) {
  CheckDemos(data.train, "train");
  CheckDemos(data.val, "val");
  CheckDemos(data.test, "test");
  if (o.hyper.batch < 1 || o.hyper.history < 1 || o.runs_per_batch < 1 || o.hyper.lr <= 0) {
    throw std::invalid_argument("batch, history, runs per batch and lr must be positive");
  }
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const int h = o.hyper.history;
  const NetShape shape = NetShape::From(o.hyper);
  ModelRecord m;
  m.rep = o.rep;
  m.hyper = o.hyper;
  m.train_demo_ids = Ids(data.train);
  m.val_demo_ids = Ids(data.val);
  m.test_demo_ids = Ids(data.test);
  m.split_seed = data.split_seed;
  m.norm = FitNormalisation(data.train, o.rep);

  ChunkCapacity cap;
  if (o.mode == BatchMode::kFrameSharing) {
    cap.windows = (o.hyper.batch + o.runs_per_batch - 1) / o.runs_per_batch;
    cap.frames = cap.windows + h - 1;
    cap.chunks = o.runs_per_batch;
  } else {
    cap.windows = kIidChunkWindows;
    cap.frames = kIidChunkWindows * h;
    cap.chunks = (o.hyper.batch + kIidChunkWindows - 1) / kIidChunkWindows;
  }
  BatchTrainer trainer(shape, h, o.rep, m.norm, data.train, cap, o.threads, o.background);
  Evaluator eval(shape, h, &trainer.pool());  // the trainer's threads, idle between steps
  const std::vector<float> init = InitParams(shape, o.hyper.seed);
  AlignedVector<float> params(init.begin(), init.end());
  AlignedVector<float> grads(params.size()), best = params;
  Adam adam(params.size(), o.hyper.lr);
  Rng rng(o.hyper.seed ^ 0xba7c4e5ULL);
  std::vector<Chunk> chunks(cap.chunks);

  std::vector<Batch> plan = PlanEpoch(data.train, o, rng);
  const EpochBudget budget = TrainLength(o.hyper, o.min_steps, static_cast<int>(plan.size()));
  const int epochs = budget.most;
  const long total_steps = long(epochs) * long(plan.size());
  double best_val = std::numeric_limits<double>::infinity();
  double patience_best = std::numeric_limits<double>::infinity();  // the last real improvement
  int patience_epoch = 0;
  double last_val = std::numeric_limits<double>::quiet_NaN();
  long steps = 0;
  int ran = 0;
  for (int epoch = 1; epoch <= epochs; ++epoch) {
    const double epoch_start = elapsed();
    if (epoch > 1) plan = PlanEpoch(data.train, o, rng);
    double loss_sum = 0;
    for (std::size_t b = 0; b < plan.size(); ++b) {
      if (cancel != nullptr && cancel->load()) throw TrainingCancelled();
      const Batch& batch = plan[b];
      for (std::size_t c = 0; c < batch.size(); ++c) BuildChunk(data.train, batch[c], h, chunks[c]);
      const double loss =
          trainer.Gradient(params, std::span<const Chunk>(chunks.data(), batch.size()), grads);
      adam.Step(params, grads, &trainer.pool());
      loss_sum += loss;
      ++steps;
      if (progress) {
        const double eta = elapsed() / steps * double(std::max(0L, total_steps - steps));
        progress({epoch, epochs, int(b) + 1, int(plan.size()), loss, last_val, eta, budget.least,
                  o.hyper.patience});
      }
    }
    const double step_end = elapsed();
    const MseReport val = eval.Evaluate(params, o.rep, m.norm, data.val);
    if (stats != nullptr) {
      stats->step_seconds += step_end - epoch_start;
      stats->eval_seconds += elapsed() - step_end;
      stats->eval_windows += Windows(data.val);
      stats->step_windows += Windows(data.train);
      stats->epochs = epoch;
    }
    last_val = val.overall;
    m.curve.push_back({epoch, loss_sum / double(plan.size()), val.overall, elapsed()});
    if (val.overall < best_val) {  // NaN never counts as better
      best_val = val.overall;
      best = params;
      m.best_epoch = epoch;
    }
    if (val.overall < patience_best * (1.0 - kMinImprovement)) {
      patience_best = val.overall;
      patience_epoch = epoch;
    }
    ran = epoch;
    const bool patient =
        o.hyper.patience > 0 && epoch >= budget.least && epoch - patience_epoch >= o.hyper.patience;
    if (patient) break;
  }
  if (m.best_epoch == 0) throw std::runtime_error("training diverged: val MSE was never finite");
  m.weights.assign(best.begin(), best.end());
  const double final_start = elapsed();
  m.train_mse = eval.Evaluate(best, o.rep, m.norm, data.train);
  m.val_mse = eval.Evaluate(best, o.rep, m.norm, data.val);
  m.test_mse = eval.Evaluate(best, o.rep, m.norm, data.test);
  if (stats != nullptr) {
    stats->eval_seconds += elapsed() - final_start;
    stats->eval_windows += Windows(data.train) + Windows(data.val) + Windows(data.test);
  }
  m.wall_seconds = elapsed();
  const std::string why = o.hyper.patience == 0 ? "a fixed length"
                          : ran < epochs
                              ? "no 0.5% gain in " + std::to_string(o.hyper.patience) + " epochs"
                              : "its budget of " + std::to_string(epochs) + " epochs";
  m.notes = "trained " + std::to_string(ran) + " epochs (" + std::to_string(steps) +
            " Adam steps, at least " + std::to_string(budget.least) + " epochs and " +
            std::to_string(o.min_steps) + " steps), stopped by " + why + "; batches: " +
            (o.mode == BatchMode::kFrameSharing
                 ? std::to_string(o.runs_per_batch) + " contiguous runs of " +
                       std::to_string(cap.windows) + " windows"
                 : std::string("i.i.d. windows")) +
            "; target std floor " + std::to_string(kStdFloor) + " rad";
  return m;
}

EpochBudget TrainLength(const HyperParams& hyper, int min_steps, int steps_per_epoch) {
  const int per = std::max(1, steps_per_epoch);
  const int for_steps = (std::max(0, min_steps) + per - 1) / per;
  const int most = std::max({1, hyper.epochs, for_steps});
  if (hyper.patience <= 0) return {most, most};
  return {std::min(most, std::max(hyper.patience, for_steps)), most};
}

}  // namespace bc::nn
