#include "engine/nn/lstm.hpp"

#include <algorithm>
#include <cassert>

#include "engine/nn/eigen_views.hpp"
#include "engine/nn/gemm.hpp"

namespace bc::nn {

template <typename S>
void Lstm<S>::Reserve(int windows, int steps) {
  const std::size_t g = static_cast<std::size_t>(shape_.Gates()) * windows * steps;
  const std::size_t hs = static_cast<std::size_t>(shape_.hidden) * windows;
  if (gates_.size() < g) {
    gates_.resize(g);
    da_.resize(g);
  }
  if (c_.size() < hs * (steps + 1)) {
    c_.resize(hs * (steps + 1));
    h_.resize(hs * (steps + 1));
    tc_.resize(hs * steps);
  }
  if (dh_.size() < hs) {
    dh_.resize(hs);
    dc_.resize(hs);
  }
}

template <typename S>
void Lstm<S>::Project(const S* params, const S* x, int n, S* pool) const {
  const int g = shape_.Gates();
  MatMap<S> p(pool, g, n);
  Gemm<S>(true, false, g, n, shape_.in, params + shape_.WihOffset(), shape_.in, x, shape_.in, S(0),
          pool, g);
  p.colwise() += ConstVecMap<S>(params + shape_.BihOffset(), g) +
                 ConstVecMap<S>(params + shape_.BhhOffset(), g);
}

template <typename S>
void Lstm<S>::ProjectBackward(const S* params, const S* x, const S* dpool, int n, S* dparams,
                              S* dx) const {
  const int g = shape_.Gates();
  ConstMatMap<S> dp(dpool, g, n);
  Gemm<S>(false, true, shape_.in, g, n, x, shape_.in, dpool, g, S(1), dparams + shape_.WihOffset(),
          shape_.in);
  const Vec<S> db = dp.rowwise().sum();
  VecMap<S>(dparams + shape_.BihOffset(), g) += db;
  VecMap<S>(dparams + shape_.BhhOffset(), g) += db;
  if (dx != nullptr) {
    Gemm<S>(false, false, shape_.in, n, g, params + shape_.WihOffset(), shape_.in, dpool, g, S(0),
            dx, shape_.in);
  }
}

template <typename S>
void Lstm<S>::Forward(const S* params, const S* pool, const int* idx, int windows, int steps) {
  assert(gates_.size() >= static_cast<std::size_t>(shape_.Gates()) * windows * steps);
  windows_ = windows;
  steps_ = steps;
  idx_ = idx;
  const int hd = shape_.hidden, g = shape_.Gates(), b = windows;
  MatMap<S>(c_.data(), hd, b).setZero();
  MatMap<S>(h_.data(), hd, b).setZero();
  for (int t = 0; t < steps; ++t) {
    MatMap<S> a(gates_.data() + static_cast<std::size_t>(t) * g * b, g, b);
    for (int w = 0; w < b; ++w)
      a.col(w) = ConstVecMap<S>(pool + std::size_t(idx[t * b + w]) * g, g);
    ConstMatMap<S> h_prev(h_.data() + static_cast<std::size_t>(t) * hd * b, hd, b);
    if (t > 0) {  // a += W_hh h_prev; h_0 = 0
      Gemm<S>(true, false, g, b, hd, params + shape_.WhhOffset(), hd, h_prev.data(), hd, S(1),
              a.data(), g);
    }
    auto i = a.topRows(hd);
    auto f = a.middleRows(hd, hd);
    auto gg = a.middleRows(2 * hd, hd);
    auto o = a.bottomRows(hd);
    i = (S(1) + (-i.array()).exp()).inverse().matrix();
    f = (S(1) + (-f.array()).exp()).inverse().matrix();
    gg = gg.array().tanh().matrix();
    o = (S(1) + (-o.array()).exp()).inverse().matrix();
    ConstMatMap<S> c_prev(c_.data() + static_cast<std::size_t>(t) * hd * b, hd, b);
    MatMap<S> c(c_.data() + static_cast<std::size_t>(t + 1) * hd * b, hd, b);
    MatMap<S> tc(tc_.data() + static_cast<std::size_t>(t) * hd * b, hd, b);
    MatMap<S> h(h_.data() + static_cast<std::size_t>(t + 1) * hd * b, hd, b);
    c = (f.array() * c_prev.array() + i.array() * gg.array()).matrix();
    tc = c.array().tanh().matrix();
    h = (o.array() * tc.array()).matrix();
  }
}

template <typename S>
const S* Lstm<S>::LastHidden() const {
  return h_.data() + static_cast<std::size_t>(steps_) * shape_.hidden * windows_;
}

template <typename S>
void Lstm<S>::Backward(const S* params, const S* dh_last, S* dparams, S* dpool) {
  const int hd = shape_.hidden, g = shape_.Gates(), b = windows_, steps = steps_;
  MatMap<S> dh(dh_.data(), hd, b), dc(dc_.data(), hd, b);
  dh = ConstMatMap<S>(dh_last, hd, b);
  dc.setZero();
  for (int t = steps - 1; t >= 0; --t) {
    ConstMatMap<S> a(gates_.data() + static_cast<std::size_t>(t) * g * b, g, b);
    MatMap<S> da(da_.data() + static_cast<std::size_t>(t) * g * b, g, b);
    ConstMatMap<S> c_prev(c_.data() + static_cast<std::size_t>(t) * hd * b, hd, b);
    ConstMatMap<S> tc(tc_.data() + static_cast<std::size_t>(t) * hd * b, hd, b);
    const auto i = a.topRows(hd).array();
    const auto f = a.middleRows(hd, hd).array();
    const auto gg = a.middleRows(2 * hd, hd).array();
    const auto o = a.bottomRows(hd).array();
    dc.array() += dh.array() * o * (S(1) - tc.array().square());
    da.bottomRows(hd) = (dh.array() * tc.array() * o * (S(1) - o)).matrix();
    da.topRows(hd) = (dc.array() * gg * i * (S(1) - i)).matrix();
    da.middleRows(hd, hd) = (dc.array() * c_prev.array() * f * (S(1) - f)).matrix();
    da.middleRows(2 * hd, hd) = (dc.array() * i * (S(1) - gg.square())).matrix();
    dc.array() *= f;
    if (t > 0) {
      Gemm<S>(false, false, hd, b, g, params + shape_.WhhOffset(), hd, da.data(), g, S(0),
              dh.data(), hd);
    }
  }
  // dW_hh = sum_t da_t h_{t-1}^T; step 0 has h_0 = 0 and contributes nothing.
  if (steps > 1) {
    const std::size_t cols = static_cast<std::size_t>(b) * (steps - 1);
    Gemm<S>(false, true, hd, g, static_cast<int>(cols), h_.data() + static_cast<std::size_t>(hd) * b,
            hd, da_.data() + static_cast<std::size_t>(g) * b, g, S(1),
            dparams + shape_.WhhOffset(), hd);
  }
  for (int t = 0; t < steps; ++t) {
    for (int w = 0; w < b; ++w) {
      VecMap<S>(dpool + std::size_t(idx_[t * b + w]) * g, g) +=
          ConstVecMap<S>(da_.data() + (static_cast<std::size_t>(t) * b + w) * g, g);
    }
  }
}

template class Lstm<float>;
template class Lstm<double>;

}  // namespace bc::nn
