#include "engine/nn/conv2d.hpp"

#include <algorithm>
#include <cassert>
#include <type_traits>

#include "engine/nn/direct_conv.hpp"
#include "engine/nn/eigen_views.hpp"
#include "engine/nn/gemm.hpp"

namespace bc::nn {

template <typename S>
void Conv2d<S>::Reserve(int frames, bool input_grad) {
  const std::size_t n =
      static_cast<std::size_t>(shape_.Taps()) * shape_.OutSide() * shape_.OutSide() * frames;
  if (cols_.size() < n) cols_.resize(n);
  if (input_grad && dcols_.size() < n) dcols_.resize(n);
  const std::size_t image = std::size_t(shape_.in_side) * shape_.in_side * shape_.in_c;
  if (x_.size() < image) x_.resize(image);
}

namespace {

// Walks the im2col matrix in memory order, one kernel row at a time: for
// every frame, output pixel and kernel row ky, calls
// op(col, src, lead, len) where col -> the k * in_c entries of that kernel
// row in the column, and the taps kx in [lead, lead + len) read the input
// pixels src .. src + len * in_c contiguously (the other taps are padding;
// len == 0 when the whole row is). `image(f)` is frame f's HWC image.
template <typename Image, typename Col, typename Op>
void ForEachKernelRow(const ConvShape& s, int first, int frames, Image image, Col* col, Op op) {
  const int os = s.OutSide();
  const std::size_t row = std::size_t(s.k) * s.in_c;
  for (int f = first; f < first + frames; ++f) {
    auto* img = image(f);
    for (int oy = 0; oy < os; ++oy) {
      for (int ox = 0; ox < os; ++ox) {
        const int ix0 = ox * s.stride - s.pad;
        const int lead = ix0 < 0 ? -ix0 : 0;
        const int end = std::min(s.k, s.in_side - ix0);
        for (int ky = 0; ky < s.k; ++ky) {
          const int iy = oy * s.stride - s.pad + ky;
          if (iy >= 0 && iy < s.in_side && end > lead) {
            op(col, img + (std::size_t(iy) * s.in_side + ix0 + lead) * s.in_c, lead, end - lead);
          }
          col += row;
        }
      }
    }
  }
}

// dst[0, n) (op)= src[0, n). The row lengths of the station's network (k *
// in_c = 15, 48, 96, 192 floats) get a compile-time count, so the compiler
// emits a few vector moves instead of a loop or a memmove call.
template <typename D, typename Src, typename Op>
inline void RowOp(D* dst, const Src* src, int n, Op op) {
  auto fixed = [&](auto count) {
    for (int j = 0; j < decltype(count)::value; ++j) op(dst[j], src[j]);
  };
  switch (n) {
    case 15:
      return fixed(std::integral_constant<int, 15>{});
    case 48:
      return fixed(std::integral_constant<int, 48>{});
    case 96:
      return fixed(std::integral_constant<int, 96>{});
    case 192:
      return fixed(std::integral_constant<int, 192>{});
    default:
      for (int j = 0; j < n; ++j) op(dst[j], src[j]);
  }
}

}  // namespace

template <typename S>
void Conv2d<S>::Im2col(const S* in, int frames) {
  const ConvShape& s = shape_;
  assert(cols_.size() >= std::size_t(s.Taps()) * s.OutSide() * s.OutSide() * frames);
  const std::size_t frame_size = std::size_t(s.in_side) * s.in_side * s.in_c;
  const int c = s.in_c;
  ForEachKernelRow(
      s, 0, frames, [&](int f) { return in + f * frame_size; }, cols_.data(),
      [c](S* col, const S* src, int lead, int len) {
        RowOp(col + std::size_t(lead) * c, src, len * c, [](S& d, S v) { d = v; });
      });
}

namespace {
// One frame's im2col from its bytes (x = byte / 255) into `cols`, through
// the cache-resident image `x`.
template <typename S>
void FrameColsFromBytes(const ConvShape& s, const std::uint8_t* bytes, S* x, S* cols) {
  const std::size_t frame_size = std::size_t(s.in_side) * s.in_side * s.in_c;
  for (std::size_t k = 0; k < frame_size; ++k) x[k] = S(bytes[k]) / S(255);
  const int c = s.in_c;
  ForEachKernelRow(
      s, 0, 1, [x](int) { return static_cast<const S*>(x); }, cols,
      [c](S* col, const S* src, int lead, int len) {
        RowOp(col + std::size_t(lead) * c, src, len * c, [](S& d, S v) { d = v; });
      });
}
}  // namespace

template <typename S>
void Conv2d<S>::Im2colBytes(const std::uint8_t* const* frames, int n) {
  const ConvShape& s = shape_;
  assert(cols_.size() >= std::size_t(s.Taps()) * s.OutSide() * s.OutSide() * n);
  const std::size_t frame_cols = std::size_t(s.Taps()) * s.OutSide() * s.OutSide();
  assert(x_.size() >= std::size_t(s.in_side) * s.in_side * s.in_c);
  // One frame at a time: x = byte / 255 into a cache-resident image, then
  // im2col from it.
  for (int f = 0; f < n; ++f)
    FrameColsFromBytes(s, frames[f], x_.data(), cols_.data() + f * frame_cols);
}

template <typename S>
void Conv2d<S>::FromCols(const S* params, int frames, S* out, bool relu) {
  BlockFromCols(params, frames, out, relu, cols_.data());
}

template <typename S>
void Conv2d<S>::BlockFromCols(const S* params, int frames, S* out, bool relu, const S* cols) {
  const ConvShape& s = shape_;
  const int os = s.OutSide(), taps = s.Taps(), pixels = os * os * frames;
  // z [out_c, pixels] = W cols; W is row-major [out_c, taps].
  Gemm<S>(true, false, s.out_c, pixels, taps, params, taps, cols, taps, S(0), out, s.out_c);
  // Bias (and ReLU) in one pass: the same single add (and max) per element
  // as z.colwise() += b followed by a ReLU pass.
  const S* b = params + s.WeightCount();
  const int oc = s.out_c;
  for (int p = 0; p < pixels; ++p) {
    S* zc = out + std::size_t(p) * oc;
    if (relu) {
      for (int o = 0; o < oc; ++o) zc[o] = std::max(zc[o] + b[o], S(0));
    } else {
      for (int o = 0; o < oc; ++o) zc[o] = zc[o] + b[o];
    }
  }
}

template <typename S>
int Conv2d<S>::BlockFrames() const {
  const std::size_t frame = sizeof(S) * shape_.Taps() * shape_.OutSide() * shape_.OutSide();
  return static_cast<int>(std::max<std::size_t>(1, kBlockBytes / frame));
}

template <typename S>
bool Conv2d<S>::ReserveDirect(int frames, bool input_grad) {
  (void)frames;  // one frame at a time: the buffers do not scale with it
  if (!direct::Supports(shape_) || (input_grad && !direct::SupportsInput(shape_))) return false;
  direct_ = true;
  const int ps = direct::PaddedSide(shape_);
  const std::size_t padded = std::size_t(ps) * ps * shape_.in_c;
  if (xpad_.size() < padded) xpad_.assign(padded, S(0));  // the border stays zero
  if (input_grad) {
    const direct::DzRange r = direct::DzRangeOf(shape_);
    const std::size_t dz = std::size_t(r.count) * r.count * shape_.out_c;
    if (dzpad_.size() < dz) dzpad_.assign(dz, S(0));
  }
  wt_.resize(shape_.WeightCount());
  dwt_.resize(shape_.WeightCount());
  return true;
}

template <typename S>
void Conv2d<S>::ReserveBytes(int frames) {
  byte_frames_.reserve(frames);
  if (ReserveDirect(frames, false)) return;
  const std::size_t frame_cols = std::size_t(shape_.Taps()) * shape_.OutSide() * shape_.OutSide();
  const std::size_t n = frame_cols * std::min(frames, BlockFrames());
  // Zero-initialised: im2col never writes the padding taps.
  if (block_cols_.size() < n) block_cols_.resize(n);
  const std::size_t image = std::size_t(shape_.in_side) * shape_.in_side * shape_.in_c;
  if (x_.size() < image) x_.resize(image);
}

template <typename S>
template <typename PadFrame>
void Conv2d<S>::DirectForward(const S* params, int n, S* out, bool relu, PadFrame pad) {
  const std::size_t frame_out = std::size_t(shape_.out_c) * shape_.OutSide() * shape_.OutSide();
  direct::TransposeWeights(shape_, params, wt_.data());
  const S* b = params + shape_.WeightCount();
  for (int f = 0; f < n; ++f) {
    pad(f, xpad_.data());
    direct::Forward(shape_, xpad_.data(), wt_.data(), b, relu, out + f * frame_out);
  }
}

template <typename S>
template <typename PadFrame>
void Conv2d<S>::DirectBackward(const S* params, const S* dout, int n, S* dparams, S* din,
                               const S* mask, PadFrame pad) {
  const ConvShape& s = shape_;
  const int taps = s.Taps(), frame_pixels = s.OutSide() * s.OutSide();
  ConstMatMap<S> dz(dout, s.out_c, frame_pixels * n);
  VecMap<S>(dparams + s.WeightCount(), s.out_c) += dz.rowwise().sum();
  std::fill(dwt_.begin(), dwt_.end(), S(0));
  const std::size_t frame_out = std::size_t(s.out_c) * frame_pixels;
  const std::size_t frame_in = std::size_t(s.in_side) * s.in_side * s.in_c;
  for (int f = 0; f < n; ++f) {
    pad(f, xpad_.data());
    direct::BackwardWeights(s, xpad_.data(), dout + f * frame_out, dwt_.data());
    if (din != nullptr) {
      direct::PadDz(s, dout + f * frame_out, dzpad_.data());
      direct::InputGrad(s, params, dzpad_.data(), mask == nullptr ? nullptr : mask + f * frame_in,
                        din + f * frame_in);
    }
  }
  for (int o = 0; o < s.out_c; ++o)
    for (int t = 0; t < taps; ++t)
      dparams[std::size_t(o) * taps + t] += dwt_[std::size_t(t) * s.out_c + o];
}

template <typename S>
void Conv2d<S>::ForwardDirect(const S* params, const S* in, int frames, S* out, bool relu) {
  assert(direct_);
  direct_in_ = in;
  const std::size_t frame_in = std::size_t(shape_.in_side) * shape_.in_side * shape_.in_c;
  DirectForward(params, frames, out, relu,
                [&](int f, S* xpad) { direct::Pad(shape_, in + f * frame_in, xpad); });
}

template <typename S>
void Conv2d<S>::BackwardDirect(const S* params, const S* dout, int frames, S* dparams, S* din,
                               const S* mask) {
  assert(direct_ && direct_in_ != nullptr && (din == nullptr || !dzpad_.empty()));
  const S* in = direct_in_;
  const std::size_t frame_in = std::size_t(shape_.in_side) * shape_.in_side * shape_.in_c;
  DirectBackward(params, dout, frames, dparams, din, mask,
                 [&](int f, S* xpad) { direct::Pad(shape_, in + f * frame_in, xpad); });
}

template <typename S>
int Conv2d<S>::BlockColsFromBytes(int f0, int n) {
  const std::size_t frame_cols = std::size_t(shape_.Taps()) * shape_.OutSide() * shape_.OutSide();
  const int count = std::min(BlockFrames(), n - f0);
  assert(block_cols_.size() >= frame_cols * count);
  for (int f = 0; f < count; ++f) {
    FrameColsFromBytes(shape_, byte_frames_[f0 + f], x_.data(),
                       block_cols_.data() + f * frame_cols);
  }
  return count;
}

template <typename S>
void Conv2d<S>::ForwardBytes(const S* params, const std::uint8_t* const* frames, int n, S* out,
                             bool relu) {
  const std::size_t frame_out = std::size_t(shape_.out_c) * shape_.OutSide() * shape_.OutSide();
  assert(byte_frames_.capacity() >= static_cast<std::size_t>(n));
  byte_frames_.assign(frames, frames + n);
  if (direct_) {
    DirectForward(params, n, out, relu,
                  [&](int f, S* xpad) { direct::PadFromBytes(shape_, byte_frames_[f], xpad); });
    return;
  }
  for (int f0 = 0; f0 < n;) {
    const int m = BlockColsFromBytes(f0, n);
    BlockFromCols(params, m, out + f0 * frame_out, relu, block_cols_.data());
    f0 += m;
  }
}

template <typename S>
void Conv2d<S>::BackwardBytes(const S* dout, int n, S* dparams) {
  const ConvShape& s = shape_;
  assert(n <= static_cast<int>(byte_frames_.size()));
  if (direct_) {
    DirectBackward(nullptr, dout, n, dparams, nullptr, nullptr,
                   [&](int f, S* xpad) { direct::PadFromBytes(s, byte_frames_[f], xpad); });
    return;
  }
  const int taps = s.Taps(), frame_pixels = s.OutSide() * s.OutSide();
  ConstMatMap<S> dz(dout, s.out_c, frame_pixels * n);
  VecMap<S>(dparams + s.WeightCount(), s.out_c) += dz.rowwise().sum();
  for (int f0 = 0; f0 < n;) {
    const int m = BlockColsFromBytes(f0, n);
    // dW += dz_block cols_block^T, as its transpose (dW is row-major).
    Gemm<S>(false, true, taps, s.out_c, frame_pixels * m, block_cols_.data(), taps,
            dout + std::size_t(f0) * frame_pixels * s.out_c, s.out_c, S(1), dparams, taps);
    f0 += m;
  }
}

template <typename S>
void Conv2d<S>::Forward(const S* params, const S* in, int frames, S* out) {
  Im2col(in, frames);
  FromCols(params, frames, out, false);
}

template <typename S>
void Conv2d<S>::BackwardToCols(const S* params, const S* dout, int frames, S* dparams,
                               bool input_grad) {
  const ConvShape& s = shape_;
  const int os = s.OutSide(), taps = s.Taps(), pixels = os * os * frames;
  ConstMatMap<S> dz(dout, s.out_c, pixels);
  VecMap<S> db(dparams + s.WeightCount(), s.out_c);
  // dW += dz cols^T, computed as its transpose (dW is row-major): cols dz^T.
  Gemm<S>(false, true, taps, s.out_c, pixels, cols_.data(), taps, dout, s.out_c, S(1), dparams,
          taps);
  db += dz.rowwise().sum();
  if (!input_grad) return;
  assert(dcols_.size() >= static_cast<std::size_t>(taps) * pixels);
  // dcols [taps, pixels] = W^T dz (W row-major is W^T column-major). Col2im
  // leaves the columns it read at +0, so accumulating into them is the same
  // product without a whole-buffer memset.
  Gemm<S>(false, false, taps, pixels, s.out_c, params, taps, dout, s.out_c,
          dcols_dirty_ ? S(0) : S(1), dcols_.data(), taps);
  dcols_dirty_ = true;
  dcols_frames_ = frames;
}

template <typename S>
void Conv2d<S>::Col2im(int frames, S* din, const S* mask) {
  // col2im: scatter-add every tap back onto the input pixel it read, one
  // frame at a time so the frame's input gradient stays in cache for the
  // zero fill, the adds (in the same order for every pixel as a whole-batch
  // pass) and the ReLU mask.
  const ConvShape& s = shape_;
  const std::size_t frame_size = std::size_t(s.in_side) * s.in_side * s.in_c;
  const std::size_t frame_cols = std::size_t(s.Taps()) * s.OutSide() * s.OutSide();
  const int c = s.in_c;
  for (int f = 0; f < frames; ++f) {
    S* img = din + f * frame_size;
    S* dcols = dcols_.data() + f * frame_cols;
    std::fill(img, img + frame_size, S(0));
    ForEachKernelRow(
        s, 0, 1, [img](int) { return img; }, static_cast<const S*>(dcols),
        [c](const S* col, S* px, int lead, int len) {
          RowOp(px, col + std::size_t(lead) * c, len * c, [](S& d, S v) { d += v; });
        });
    std::fill(dcols, dcols + frame_cols, S(0));  // in cache; see BackwardToCols
    if (mask != nullptr) {
      const S* m = mask + f * frame_size;
      for (std::size_t k = 0; k < frame_size; ++k)
        if (m[k] <= S(0)) img[k] = S(0);
    }
  }
  if (frames >= dcols_frames_) dcols_dirty_ = false;
}

template <typename S>
void Conv2d<S>::Backward(const S* params, const S* dout, int frames, S* dparams, S* din) {
  BackwardToCols(params, dout, frames, dparams, din != nullptr);
  if (din != nullptr) Col2im(frames, din, nullptr);
}

template class Conv2d<float>;
template class Conv2d<double>;

}  // namespace bc::nn
