#include "app/sweep/train_plan.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

#include "engine/nn/split.hpp"
#include "engine/nn/trainer.hpp"

namespace bc::app {
namespace {

std::vector<nn::DemoKey> Keys(std::span<const PoolDemo> pool) {
  std::vector<nn::DemoKey> keys;
  for (const PoolDemo& d : pool) {
    if (d.frames >= 2) keys.push_back({d.id, d.offset});
  }
  return keys;
}

}  // namespace

int MaxTrainDemos(std::span<const PoolDemo> pool, std::uint64_t split_seed) {
  const std::vector<nn::DemoKey> keys = Keys(pool);
  try {
    return static_cast<int>(nn::SplitDemos(keys, split_seed).train.size());
  } catch (const std::invalid_argument&) {
    return 0;
  }
}

int EpochsRun(int epochs, int patience, int min_steps, int steps_per_epoch) {
  if (steps_per_epoch <= 0) return epochs;
  HyperParams h;
  h.epochs = epochs;
  h.patience = patience;
  return nn::TrainLength(h, min_steps, steps_per_epoch).most;
}

int StepsPerEpoch(std::span<const PoolDemo> pool, int n, std::uint64_t split_seed,
                  const HyperParams& hyper, int runs_per_batch) {
  const std::vector<nn::DemoKey> keys = Keys(pool);
  std::vector<std::int64_t> ids;
  try {
    ids = nn::SampleTrainingSet(nn::SplitDemos(keys, split_seed), keys, n, split_seed);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  std::map<std::int64_t, int> frames;
  for (const PoolDemo& d : pool) frames[d.id] = d.frames;
  const int run = std::max(1, (hyper.batch + runs_per_batch - 1) / runs_per_batch);
  // A demo of W windows starting at phase -p (p uniform in [0, run)) is cut
  // into ceil((W + p) / run) runs: count the mean over p.
  long runs_times_run = 0;
  for (std::int64_t id : ids) {
    const int windows = frames[id] - 1;
    for (int p = 0; p < run; ++p) runs_times_run += (windows + p + run - 1) / run;
  }
  const double runs = static_cast<double>(runs_times_run) / run;
  return std::max(1, static_cast<int>(std::lround(runs / runs_per_batch)));
}

}  // namespace bc::app
