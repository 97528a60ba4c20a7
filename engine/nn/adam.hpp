#pragma once
// Adam with PyTorch's defaults and update rule (torch.optim.Adam, no weight
// decay, no amsgrad), over the flat parameter vector:
//   m = b1 m + (1 - b1) g,   v = b2 v + (1 - b2) g^2
//   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
#include <span>
#include <vector>

#include "engine/nn/eigen_views.hpp"
#include "engine/nn/profile.hpp"
#include "engine/nn/worker_pool.hpp"

namespace bc::nn {

class Adam {
 public:
  /// Allocates the moment vectors; Step never allocates.
  Adam(std::size_t params, double lr, double beta1 = 0.9, double beta2 = 0.999, double eps = 1e-8);
  /// One step. With a pool the vector is split into one contiguous range per
  /// worker; the update is elementwise, so the result is the same bits.
  void Step(std::span<float> params, std::span<const float> grads, WorkerPool* pool = nullptr);
  long steps() const { return t_; }
  /// Adds each Step's time to (*profile)[Layer::kAdam] until nullptr.
  void SetProfile(LayerProfile* profile) { profile_ = profile; }

 private:
  double lr_, beta1_, beta2_, eps_;
  long t_ = 0;
  AlignedVector<float> m_, v_;
  LayerProfile* profile_ = nullptr;
};

}  // namespace bc::nn
