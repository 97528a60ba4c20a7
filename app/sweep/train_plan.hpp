#pragma once
// What the trainer will do with a request, worked out before it runs (the
// console's Train form): the largest training set the 80/10/10 split of the
// store's complete demos can serve, found with the same nn::SplitDemos that
// TrainAndStore calls, and the most epochs nn::Train will run
// (nn::TrainLength).
#include <cstdint>
#include <span>

#include "engine/records.hpp"

namespace bc::app {

/// A complete demo of the store as the trainer sees it.
struct PoolDemo {
  std::int64_t id = 0;
  double offset = 0.0;  ///< placement; < 0 left, >= 0 right
  int frames = 0;
};

/// The largest N TrainAndStore accepts for `pool` (demos with fewer than 2
/// frames are skipped, as there): the size of the split's train part; 0 when
/// the pool cannot be split (fewer than 3 demos).
int MaxTrainDemos(std::span<const PoolDemo> pool, std::uint64_t split_seed = 0);

/// The most epochs nn::Train runs (nn::TrainLength); all of them without
/// patience.
int EpochsRun(int epochs, int patience, int min_steps, int steps_per_epoch);

/// Adam steps per epoch of the frame-sharing batches over the N demos
/// SampleTrainingSet picks: each demo's frames-1 windows cut into runs of
/// ceil(batch / runs_per_batch) from a random phase, runs_per_batch runs a
/// step. The phase is drawn by the trainer, so this is the mean over it,
/// rounded (the count run can differ by a step). 0 when N cannot be served.
int StepsPerEpoch(std::span<const PoolDemo> pool, int n, std::uint64_t split_seed = 0,
                  const HyperParams& hyper = {}, int runs_per_batch = 2);

}  // namespace bc::app
