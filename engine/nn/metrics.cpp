#include "engine/nn/metrics.hpp"

#include <algorithm>

namespace bc::nn {

Evaluator::Evaluator(const NetShape& shape, int history)
    : history_(history),
      net_(shape, Capacity{kChunkWindows + history - 1, kChunkWindows + history - 1, kChunkWindows,
                           history, false}) {}

MseReport Evaluator::Evaluate(std::span<const float> weights, ActionRep rep,
                              const Normalisation& norm, std::span<const DemoData* const> demos) {
  MseReport r;
  long n = 0;
  for (int d = 0; d < static_cast<int>(demos.size()); ++d) {
    const int count = WindowCount(*demos[d]);
    for (int t0 = 0; t0 < count; t0 += kChunkWindows) {
      refs_.clear();
      for (int t = t0; t < std::min(count, t0 + kChunkWindows); ++t) refs_.push_back({d, t});
      BuildChunk(demos, refs_, history_, chunk_);
      net_.Encode(weights.data(), chunk_.frames.data(), static_cast<int>(chunk_.frames.size()));
      net_.Forward(weights.data(), chunk_.idx.data(), static_cast<int>(refs_.size()), history_);
      for (std::size_t w = 0; w < refs_.size(); ++w) {
        const int t = refs_[w].t;
        const Joints p =
            ToJointPosition(net_.Output() + w * kJointCount, norm, rep, demos[d]->joints[t]);
        for (int j = 0; j < kJointCount; ++j) {
          const double e = p[j] - demos[d]->joints[t + 1][j];
          r.per_joint[j] += e * e;
        }
        ++n;
      }
    }
  }
  if (n == 0) return r;
  for (int j = 0; j < kJointCount; ++j) {
    r.per_joint[j] /= n;
    r.overall += r.per_joint[j] / kJointCount;
  }
  return r;
}

}  // namespace bc::nn
