#include "engine/nn/adam.hpp"

#include <cassert>
#include <cmath>

namespace bc::nn {

Adam::Adam(std::size_t params, double lr, double beta1, double beta2, double eps)
    : lr_(lr), beta1_(beta1), beta2_(beta2), eps_(eps), m_(params, 0.f), v_(params, 0.f) {}

void Adam::Step(std::span<float> params, std::span<const float> grads) {
  assert(params.size() == m_.size() && grads.size() == m_.size());
  ++t_;
  const float b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  const float step = static_cast<float>(lr_ / (1.0 - std::pow(beta1_, double(t_))));
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(beta2_, double(t_))));
  const float eps = static_cast<float>(eps_);
  float* m = m_.data();
  float* v = v_.data();
  for (std::size_t i = 0; i < params.size(); ++i) {
    const float g = grads[i];
    m[i] = b1 * m[i] + (1.f - b1) * g;
    v[i] = b2 * v[i] + (1.f - b2) * g * g;
    params[i] -= step * m[i] / (std::sqrt(v[i]) * inv_sqrt_c2 + eps);
  }
}

}  // namespace bc::nn
