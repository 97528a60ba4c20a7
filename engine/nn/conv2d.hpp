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
#include <cstdint>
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
  /// im2col matrix for Backward. `frames` <= reserved. Im2col + FromCols.
  void Forward(const S* params, const S* in, int frames, S* out);

  /// Given dout = dLoss/dZ (after the caller's activation backward):
  /// dparams += dW, db; din = dLoss/dX (overwritten) when din != nullptr.
  /// BackwardToCols + Col2im.
  void Backward(const S* params, const S* dout, int frames, S* dparams, S* din);

  // The two halves of Forward and Backward, for callers that time them apart
  // or fuse the activation (Network).

  /// Fills the im2col matrix from `in` [in_c, F*in_side^2].
  void Im2col(const S* in, int frames);
  /// The same from `frames` byte images (HWC, in_c channels each), each
  /// value converted as S(byte) / S(255).
  void Im2colBytes(const std::uint8_t* const* frames, int n);
  /// out = W cols + b, then ReLU (std::max(z, 0)) when relu.
  void FromCols(const S* params, int frames, S* out, bool relu);

  // The first layer, from bytes, one frame at a time. When out_c is a
  // multiple of 16 (the station's conv1) the convolution is computed
  // directly from a zero-padded copy of the frame (direct_conv.hpp), with no
  // columns at all. Otherwise each block's columns are made, multiplied and
  // (in backward) made again while they are in cache, instead of one im2col
  // matrix for the whole batch. Frames of a block: about kBlockBytes of
  // columns.
  static constexpr std::size_t kBlockBytes = 384 * 1024;
  /// Allocates the padded frame or the block's columns, and room for
  /// `frames` frame pointers.
  void ReserveBytes(int frames);
  /// out [out_c, n*out_side^2] = conv(frames), then ReLU when relu; keeps the
  /// frame pointers (the frames must outlive BackwardBytes). n <= reserved.
  void ForwardBytes(const S* params, const std::uint8_t* const* frames, int n, S* out, bool relu);
  /// dparams += dW, db for the frames of the last ForwardBytes, given dout =
  /// dLoss/dZ; dW is summed frame by frame (block by block), in frame order.
  void BackwardBytes(const S* dout, int n, S* dparams);
  // Any layer whose out_c (and, with input_grad, in_c) is a multiple of 16,
  // computed directly (direct_conv.hpp): no im2col, no col2im.
  /// Allocates the direct path's buffers; false (nothing allocated) when the
  /// shape does not fit it, and the caller uses Reserve and the columns.
  bool ReserveDirect(int frames, bool input_grad);
  /// out = conv(in), then ReLU when relu; keeps `in` for BackwardDirect.
  void ForwardDirect(const S* params, const S* in, int frames, S* out, bool relu);
  /// dparams += dW, db for the input of the last ForwardDirect; din =
  /// dLoss/dX (overwritten, zeroed wherever mask <= 0 when mask != nullptr)
  /// when din != nullptr.
  void BackwardDirect(const S* params, const S* dout, int frames, S* dparams, S* din,
                      const S* mask);

  /// dparams += dW, db; the input-gradient columns when input_grad.
  void BackwardToCols(const S* params, const S* dout, int frames, S* dparams, bool input_grad);
  /// din = col2im(input-gradient columns of the last BackwardToCols),
  /// overwritten; when mask != nullptr (the forward input, post-ReLU) din is
  /// zeroed wherever mask <= 0. Call once after each BackwardToCols with
  /// input_grad (it consumes the columns).
  void Col2im(int frames, S* din, const S* mask);

 private:
  ConvShape shape_;
  // [Taps, F*out_side^2]. Zero-initialised by Reserve; im2col never writes
  // the padding taps, which are the same positions for every call.
  AlignedVector<S> cols_;
  // Same, for the input gradient. All +0 unless dcols_dirty_: Col2im zeroes
  // the columns it has read, so BackwardToCols can accumulate into it.
  AlignedVector<S> dcols_;
  bool dcols_dirty_ = false;
  int dcols_frames_ = 0;
  AlignedVector<S> x_;  // one frame of Im2colBytes' input, as S
  // ForwardBytes: the block's columns and the frames it read.
  AlignedVector<S> block_cols_;
  std::vector<const std::uint8_t*> byte_frames_;
  // The direct path: the padded frame and padded dz (their borders stay
  // zero), W^T, the batch's dW^T, and ForwardDirect's input.
  bool direct_ = false;
  AlignedVector<S> xpad_, dzpad_, wt_, dwt_;
  const S* direct_in_ = nullptr;
  template <typename PadFrame>
  void DirectForward(const S* params, int n, S* out, bool relu, PadFrame pad);
  template <typename PadFrame>
  void DirectBackward(const S* params, const S* dout, int n, S* dparams, S* din, const S* mask,
                      PadFrame pad);
  int BlockFrames() const;
  /// Fills block_cols_ from byte_frames_[f0, f0 + count); returns count.
  int BlockColsFromBytes(int f0, int n);
  void BlockFromCols(const S* params, int frames, S* out, bool relu, const S* cols);
};

extern template class Conv2d<float>;
extern template class Conv2d<double>;

}  // namespace bc::nn
