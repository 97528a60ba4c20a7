#pragma once
// Table I's metric: MSE in joint-position space, radians^2, over every window
// of the given demos and every joint (a delta model's prediction is a[t] +
// delta). Windows of a demo run in contiguous chunks so each frame is encoded
// once per chunk.
#include <span>
#include <vector>

#include "engine/nn/network.hpp"
#include "engine/nn/windows.hpp"

namespace bc::nn {

class Evaluator {
 public:
  /// Allocates one network for chunks of up to kChunkWindows windows.
  Evaluator(const NetShape& shape, int history);
  MseReport Evaluate(std::span<const float> weights, ActionRep rep, const Normalisation& norm,
                     std::span<const DemoData* const> demos);

  static constexpr int kChunkWindows = 64;

 private:
  int history_;
  Network<float> net_;
  Chunk chunk_;
  std::vector<WindowRef> refs_;
};

}  // namespace bc::nn
