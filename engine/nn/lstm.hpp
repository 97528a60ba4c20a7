#pragma once
// One LSTM layer with PyTorch semantics (gate order i, f, g, o; both biases;
// zero initial state), run over B windows of H steps whose inputs come from a
// shared pool of per-frame input projections:
//
//   P[:, n]  = W_ih x_n + b_ih + b_hh                 (once per distinct frame)
//   a_t      = P[:, idx(t, w)] + W_hh h_{t-1}          [4h, B]
//   i = sig(a_i), f = sig(a_f), g = tanh(a_g), o = sig(a_o)
//   c_t = f * c_{t-1} + i * g,   h_t = o * tanh(c_t),  h_0 = c_0 = 0
//
// `idx` is t-major: idx[t * B + w] is the pool column feeding window w at step
// t. Parameters, PyTorch order: W_ih [4h, in], W_hh [4h, h] (row-major),
// b_ih [4h], b_hh [4h]. Backward is BPTT over the H steps; dW_hh is one GEMM
// over all steps at the end.
//
// Sizes are checked once, when the shape is made: both >= 1 and the parameter
// count within int, so the int counts below never overflow.
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/nn/eigen_views.hpp"

namespace bc::nn {

struct LstmShape {
  int in = 0, hidden = 0;  ///< 0 only when default-constructed (no layer)
  LstmShape() = default;
  /// Throws std::invalid_argument unless in, hidden >= 1 and 4h (in + h + 2)
  /// fits int.
  LstmShape(int in_size, int hidden_size) : in(in_size), hidden(hidden_size) {
    constexpr std::int64_t kMax = std::numeric_limits<int>::max();
    if (in < 1 || hidden < 1 || hidden > kMax / 4 ||
        4 * std::int64_t{hidden} * (std::int64_t{in} + hidden + 2) > kMax) {
      throw std::invalid_argument("LSTM " + std::to_string(in) + " -> " + std::to_string(hidden) +
                                  " is empty or too big");
    }
  }
  int Gates() const { return 4 * hidden; }
  int ParamCount() const { return Gates() * in + Gates() * hidden + 2 * Gates(); }
  int WihOffset() const { return 0; }
  int WhhOffset() const { return Gates() * in; }
  int BihOffset() const { return WhhOffset() + Gates() * hidden; }
  int BhhOffset() const { return BihOffset() + Gates(); }
};

template <typename S>
class Lstm {
 public:
  explicit Lstm(const LstmShape& shape) : shape_(shape) {}
  const LstmShape& shape() const { return shape_; }

  /// Allocates the per-step state for up to `windows` x `steps` (the only
  /// allocation; Forward/Backward never allocate within that size).
  void Reserve(int windows, int steps);

  /// pool [4h, n] = W_ih x [in, n] + b_ih + b_hh.
  void Project(const S* params, const S* x, int n, S* pool) const;
  /// dparams += dW_ih, db_ih, db_hh from dpool [4h, n]; dx = W_ih^T dpool.
  void ProjectBackward(const S* params, const S* x, const S* dpool, int n, S* dparams, S* dx) const;

  /// Runs the recurrence; keeps gates and states for Backward.
  void Forward(const S* params, const S* pool, const int* idx, int windows, int steps);
  /// h_H [hidden, B] (column-major) after Forward.
  const S* LastHidden() const;

  /// BPTT from dh_H [hidden, B]: dparams += dW_hh; dpool[:, idx] += da_t
  /// (the caller zeroes dpool).
  void Backward(const S* params, const S* dh_last, S* dparams, S* dpool);

 private:
  LstmShape shape_;
  int windows_ = 0, steps_ = 0;
  const int* idx_ = nullptr;  // the caller's index, alive until Backward
  AlignedVector<S> gates_;    // [4h, B*H], post-activation i, f, g, o per step
  AlignedVector<S> c_;        // [h, B*(H+1)], c_0 = 0 first
  AlignedVector<S> h_;        // [h, B*(H+1)], h_0 = 0 first
  AlignedVector<S> tc_;       // [h, B*H], tanh(c_t)
  AlignedVector<S> da_;       // [4h, B*H], dLoss/da_t
  AlignedVector<S> dh_, dc_;  // [h, B]
};

extern template class Lstm<float>;
extern template class Lstm<double>;

}  // namespace bc::nn
