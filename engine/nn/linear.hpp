#pragma once
// Fully connected layer with PyTorch semantics over a batch of columns:
//
//   Y[out, N] = W[out, in] * X[in, N] + b[out]
//
// Parameters: W row-major [out, in] (PyTorch's layout), then b [out].
// Stateless: Backward takes the forward input back from the caller.
//
// Sizes are checked once, when the shape is made: both >= 1 and the parameter
// count within int, so the int counts below never overflow.
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace bc::nn {

struct LinearShape {
  int in = 0, out = 0;  ///< 0 only when default-constructed (no layer)
  LinearShape() = default;
  /// Throws std::invalid_argument unless in, out >= 1 and in * out + out fits int.
  LinearShape(int in_size, int out_size) : in(in_size), out(out_size) {
    if (in < 1 || out < 1 || std::int64_t{in} * out + out > std::numeric_limits<int>::max()) {
      throw std::invalid_argument("linear layer " + std::to_string(in) + " -> " +
                                  std::to_string(out) + " is empty or too big");
    }
  }
  int WeightCount() const { return in * out; }
  int ParamCount() const { return in * out + out; }
};

template <typename S>
struct Linear {
  LinearShape shape;

  /// y [out, n] = W x [in, n] + b. Never allocates.
  void Forward(const S* params, const S* x, int n, S* y) const;
  /// dparams += (dW = dy x^T, db = rowsum dy); dx = W^T dy (overwritten) if non-null.
  void Backward(const S* params, const S* x, const S* dy, int n, S* dparams, S* dx) const;
};

extern template struct Linear<float>;
extern template struct Linear<double>;

}  // namespace bc::nn
