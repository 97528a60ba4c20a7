#pragma once
// One Adam step's gradient over a batch of chunks (windows.hpp), the
// training hot path. Each chunk runs on one thread into its own gradient
// buffer; the buffers are summed in chunk order, so the gradient is
// bit-identical for any thread count (Eigen itself runs single-threaded).
// All memory is allocated by the constructor.
#include <memory>
#include <span>
#include <vector>

#include "engine/nn/network.hpp"
#include "engine/nn/profile.hpp"
#include "engine/nn/windows.hpp"
#include "engine/nn/worker_pool.hpp"

namespace bc::nn {

struct ChunkCapacity {
  int windows = 16;  ///< windows per chunk
  int frames = 35;   ///< distinct frames per chunk
  int chunks = 2;    ///< chunks per batch
};

class BatchTrainer {
 public:
  /// `background`: the pool's workers run behind normal threads (WorkerPool).
  BatchTrainer(const NetShape& shape, int history, ActionRep rep, const Normalisation& norm,
               std::span<const DemoData* const> demos, const ChunkCapacity& cap, int threads,
               bool background = false);

  /// grads = d(mean standardised MSE over the chunks' windows and joints)/d params;
  /// returns that loss. Never allocates.
  double Gradient(std::span<const float> params, std::span<const Chunk> chunks,
                  std::span<float> grads);

  int threads() const { return pool_.threads(); }
  /// The trainer's threads, idle between calls (Adam::Step can use them).
  WorkerPool& pool() { return pool_; }

  /// Per-layer counters (profile.hpp), one per worker; off by default.
  void EnableProfile(bool on);
  /// Sum over the workers since EnableProfile(true) / ClearProfile.
  LayerProfile Profile() const;
  void ClearProfile();

 private:
  NetShape shape_;
  int history_;
  ActionRep rep_;
  Normalisation norm_;
  std::vector<const DemoData*> demos_;
  ChunkCapacity cap_;
  WorkerPool pool_;
  std::vector<std::unique_ptr<Network<float>>> nets_;  // one per worker
  std::vector<AlignedVector<float>> chunk_grads_;      // one per chunk
  std::vector<AlignedVector<float>> dy_;               // [joints, windows] per worker
  std::vector<double> chunk_sse_;
  std::vector<LayerProfile> profiles_;  // one per worker when enabled
  bool profile_ = false;
};

/// Floating-point operations (multiply and add counted separately) of one
/// forward + backward pass over `frames` distinct frames and `windows`
/// windows of `steps` steps; the GEMMs only (elementwise work is small).
double TrainFlops(const NetShape& shape, double frames, double windows, int steps);

}  // namespace bc::nn
