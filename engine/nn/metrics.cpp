#include "engine/nn/metrics.hpp"

#include <algorithm>

namespace bc::nn {

Evaluator::Evaluator(const NetShape& shape, int history, WorkerPool* pool)
    : history_(history), pool_(pool) {
  const int lanes = pool != nullptr ? pool->threads() : 1;
  lanes_.reserve(lanes);
  for (int k = 0; k < lanes; ++k) {
    lanes_.push_back(Lane{
        Network<float>(shape, Capacity{kChunkWindows + history - 1, kChunkWindows + history - 1,
                                       kChunkWindows, history, false}),
        {},
        {}});
  }
}

MseReport Evaluator::Evaluate(std::span<const float> weights, ActionRep rep,
                              const Normalisation& norm, std::span<const DemoData* const> demos) {
  items_.clear();
  std::size_t n = 0;
  for (int d = 0; d < static_cast<int>(demos.size()); ++d) {
    const int count = WindowCount(*demos[d]);
    for (int t0 = 0; t0 < count; t0 += kChunkWindows) {
      const int windows = std::min(count, t0 + kChunkWindows) - t0;
      items_.push_back({d, t0, windows, n});
      n += static_cast<std::size_t>(windows);
    }
  }
  sq_.resize(n * kJointCount);
  auto chunk = [&](int task, int worker) {
    const Item& it = items_[static_cast<std::size_t>(task)];
    Lane& lane = lanes_[static_cast<std::size_t>(worker)];
    lane.refs.clear();
    for (int t = it.t0; t < it.t0 + it.count; ++t) lane.refs.push_back({it.demo, t});
    BuildChunk(demos, lane.refs, history_, lane.chunk);
    lane.net.Encode(weights.data(), lane.chunk.frames.data(),
                    static_cast<int>(lane.chunk.frames.size()));
    lane.net.Forward(weights.data(), lane.chunk.idx.data(), it.count, history_);
    const DemoData& demo = *demos[it.demo];
    for (int w = 0; w < it.count; ++w) {
      const int t = it.t0 + w;
      const Joints p =
          ToJointPosition(lane.net.Output() + w * kJointCount, norm, rep, demo.joints[t]);
      double* out = &sq_[(it.first + static_cast<std::size_t>(w)) * kJointCount];
      for (int j = 0; j < kJointCount; ++j) {
        const double e = p[j] - demo.joints[t + 1][j];
        out[j] = e * e;
      }
    }
  };
  if (pool_ != nullptr) {
    pool_->Run(static_cast<int>(items_.size()), chunk);
  } else {
    for (int k = 0; k < static_cast<int>(items_.size()); ++k) chunk(k, 0);
  }
  MseReport r;
  for (std::size_t w = 0; w < n; ++w) {  // in window order, as one thread sums
    for (int j = 0; j < kJointCount; ++j) r.per_joint[j] += sq_[w * kJointCount + j];
  }
  if (n == 0) return r;
  for (int j = 0; j < kJointCount; ++j) {
    r.per_joint[j] /= n;
    r.overall += r.per_joint[j] / kJointCount;
  }
  return r;
}

}  // namespace bc::nn
