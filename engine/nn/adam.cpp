#include "engine/nn/adam.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace bc::nn {
namespace {
// One range of the update, vectorised: adam.cpp builds with -fno-math-errno
// (engine/CMakeLists.txt), and the ranges do not overlap.
void UpdateRange(float* __restrict m, float* __restrict v, float* __restrict p,
                 const float* __restrict gr, std::size_t n, float b1, float b2, float step,
                 float inv_sqrt_c2, float eps) {
  // One rounding per operation, in the order adam.hpp states: each product
  // is its own statement, so no compiler fuses it into an add (clang would
  // within a statement, GCC in ISO mode does not), and every build computes
  // the same bits.
  for (std::size_t i = 0; i < n; ++i) {
    const float g = gr[i];
    const float m1 = b1 * m[i], m2 = (1.f - b1) * g;
    m[i] = m1 + m2;
    const float g2 = (1.f - b2) * g;
    const float v1 = b2 * v[i], v2 = g2 * g;
    v[i] = v1 + v2;
    const float num = step * m[i], den = std::sqrt(v[i]) * inv_sqrt_c2;
    p[i] -= num / (den + eps);
  }
}
}  // namespace

Adam::Adam(std::size_t params, double lr, double beta1, double beta2, double eps)
    : lr_(lr), beta1_(beta1), beta2_(beta2), eps_(eps), m_(params, 0.f), v_(params, 0.f) {}

void Adam::Step(std::span<float> params, std::span<const float> grads, WorkerPool* pool) {
  assert(params.size() == m_.size() && grads.size() == m_.size());
  const LayerTimer timer(profile_, Layer::kAdam, Pass::kForward);
  ++t_;
  const float b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  const float step = static_cast<float>(lr_ / (1.0 - std::pow(beta1_, double(t_))));
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(beta2_, double(t_))));
  const float eps = static_cast<float>(eps_);
  float* m = m_.data();
  float* v = v_.data();
  float* p = params.data();
  const float* gr = grads.data();
  const std::size_t n = params.size();
  auto range = [&](std::size_t begin, std::size_t end) {
    UpdateRange(m + begin, v + begin, p + begin, gr + begin, end - begin, b1, b2, step, inv_sqrt_c2,
                eps);
  };
  if (pool == nullptr || pool->threads() == 1) {
    range(0, n);
    return;
  }
  const int parts = pool->threads();
  const std::size_t per = (n / parts + 15) / 16 * 16;  // 64-byte multiples
  auto task = [&](int k, int) {
    const std::size_t begin = std::min(n, per * k);
    const std::size_t end = k + 1 == parts ? n : std::min(n, per * (k + 1));
    range(begin, end);
  };
  pool->Run(parts, task);
}

}  // namespace bc::nn
