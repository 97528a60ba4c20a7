#pragma once
// Conv2d with PyTorch semantics (cross-correlation, zero padding), square
// images and kernels, computed as im2col + one GEMM over a batch of frames:
//
//   Z[o, p] = b[o] + sum_{ky,kx,c} W[o, ky, kx, c] * X[c, iy(p,ky), ix(p,kx)]
//   iy = oy * stride - pad + ky,  ix = ox * stride - pad + kx
//
// Layout. An activation of F frames is a column-major [channels, F*side*side]
// matrix, column = (frame, y, x): per frame this is HWC memory, so the first
// layer reads a Frame's bytes directly. The weight is row-major
// [out_c, k*k*in_c] in (ky, kx, c) order ("OHWI"); PyTorch's OIHW order is
// restored on export (safetensors.hpp). Parameters: weight, then bias [out_c].
#include <vector>

#include "engine/nn/eigen_views.hpp"

namespace bc::nn {

struct ConvShape {
  int in_c = 0, out_c = 0, k = 0, stride = 1, pad = 0;
  int in_side = 0;  ///< input height = width, pixels
  int OutSide() const { return (in_side + 2 * pad - k) / stride + 1; }
  int Taps() const { return k * k * in_c; }  ///< im2col rows
  int WeightCount() const { return out_c * Taps(); }
  int ParamCount() const { return WeightCount() + out_c; }
  int FanIn() const { return Taps(); }
};

template <typename S>
class Conv2d {
 public:
  explicit Conv2d(const ConvShape& shape) : shape_(shape) {}
  const ConvShape& shape() const { return shape_; }

  /// Allocates the im2col buffers for up to `frames` frames (the only
  /// allocation; Forward/Backward never allocate within that size).
  void Reserve(int frames, bool input_grad);

  /// out [out_c, F*out_side^2] = conv(in [in_c, F*in_side^2]). Keeps the
  /// im2col matrix for Backward. `frames` <= reserved.
  void Forward(const S* params, const S* in, int frames, S* out);

  /// Given dout = dLoss/dZ (after the caller's activation backward):
  /// dparams += dW, db; din = dLoss/dX (overwritten) when din != nullptr.
  void Backward(const S* params, const S* dout, int frames, S* dparams, S* din);

 private:
  ConvShape shape_;
  AlignedVector<S> cols_;   // [Taps, F*out_side^2]
  AlignedVector<S> dcols_;  // same, for the input gradient
};

extern template class Conv2d<float>;
extern template class Conv2d<double>;

}  // namespace bc::nn
