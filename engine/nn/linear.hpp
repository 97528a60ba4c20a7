#pragma once
// Fully connected layer with PyTorch semantics over a batch of columns:
//
//   Y[out, N] = W[out, in] * X[in, N] + b[out]
//
// Parameters: W row-major [out, in] (PyTorch's layout), then b [out].
// Stateless: Backward takes the forward input back from the caller.
namespace bc::nn {

struct LinearShape {
  int in = 0, out = 0;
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
