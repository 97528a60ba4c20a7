#pragma once
// Table I's metric: MSE in joint-position space, radians^2, over every window
// of the given demos and every joint (a delta model's prediction is a[t] +
// delta). Windows of a demo run in contiguous chunks so each frame is encoded
// once per chunk. With a worker pool the chunks are spread over its threads,
// each with its own network; every chunk is the same as on one thread and
// the errors are summed in window order afterwards, so the result is
// bit-identical for any thread count.
#include <span>
#include <vector>

#include "engine/nn/network.hpp"
#include "engine/nn/windows.hpp"
#include "engine/nn/worker_pool.hpp"

namespace bc::nn {

class Evaluator {
 public:
  /// Allocates one network (per thread of `pool`, when given: Evaluate then
  /// runs on it) for chunks of up to kChunkWindows windows.
  Evaluator(const NetShape& shape, int history, WorkerPool* pool = nullptr);
  MseReport Evaluate(std::span<const float> weights, ActionRep rep, const Normalisation& norm,
                     std::span<const DemoData* const> demos);

  static constexpr int kChunkWindows = 64;

 private:
  struct Lane {  // one thread's network and buffers
    Network<float> net;
    Chunk chunk;
    std::vector<WindowRef> refs;
  };
  struct Item {  // one chunk: demo, first window, windows, where its errors go
    int demo, t0, count;
    std::size_t first;
  };
  int history_;
  WorkerPool* pool_;
  std::vector<Lane> lanes_;
  std::vector<Item> items_;
  std::vector<double> sq_;  // [window][joint] squared errors, in window order
};

}  // namespace bc::nn
