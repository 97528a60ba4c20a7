#include "engine/nn/conv2d.hpp"

#include <algorithm>
#include <cassert>

#include "engine/nn/eigen_views.hpp"

namespace bc::nn {

template <typename S>
void Conv2d<S>::Reserve(int frames, bool input_grad) {
  const std::size_t n =
      static_cast<std::size_t>(shape_.Taps()) * shape_.OutSide() * shape_.OutSide() * frames;
  if (cols_.size() < n) cols_.resize(n);
  if (input_grad && dcols_.size() < n) dcols_.resize(n);
}

namespace {

// Walks the im2col matrix in memory order: for every frame, output pixel and
// tap (ky, kx), calls op(col, pixel) with col -> in_c entries of the column
// and pixel -> the in_c channels of the input pixel read (nullptr in padding).
template <typename S, typename Img, typename Col, typename Op>
void ForEachTap(const ConvShape& s, int frames, Img* image, Col* col, Op op) {
  const int os = s.OutSide();
  const std::size_t frame_size = std::size_t(s.in_side) * s.in_side * s.in_c;
  for (int f = 0; f < frames; ++f) {
    Img* img = image + f * frame_size;
    for (int oy = 0; oy < os; ++oy) {
      for (int ox = 0; ox < os; ++ox) {
        for (int ky = 0; ky < s.k; ++ky) {
          const int iy = oy * s.stride - s.pad + ky;
          for (int kx = 0; kx < s.k; ++kx) {
            const int ix = ox * s.stride - s.pad + kx;
            const bool inside = iy >= 0 && iy < s.in_side && ix >= 0 && ix < s.in_side;
            op(col, inside ? img + (std::size_t(iy) * s.in_side + ix) * s.in_c : nullptr);
            col += s.in_c;
          }
        }
      }
    }
  }
}

}  // namespace

template <typename S>
void Conv2d<S>::Forward(const S* params, const S* in, int frames, S* out) {
  const ConvShape& s = shape_;
  const int os = s.OutSide(), taps = s.Taps(), pixels = os * os * frames;
  assert(cols_.size() >= static_cast<std::size_t>(taps) * pixels);
  // im2col: each output pixel's column holds in_c contiguous channels per tap.
  ForEachTap<S>(s, frames, in, cols_.data(), [&](S* col, const S* px) {
    if (px == nullptr) {
      std::fill(col, col + s.in_c, S(0));
    } else {
      std::copy(px, px + s.in_c, col);
    }
  });
  ConstRowMatMap<S> w(params, s.out_c, taps);
  ConstVecMap<S> b(params + s.WeightCount(), s.out_c);
  ConstMatMap<S> cols(cols_.data(), taps, pixels);
  MatMap<S> z(out, s.out_c, pixels);
  z.noalias() = w * cols;
  z.colwise() += b;
}

template <typename S>
void Conv2d<S>::Backward(const S* params, const S* dout, int frames, S* dparams, S* din) {
  const ConvShape& s = shape_;
  const int os = s.OutSide(), taps = s.Taps(), pixels = os * os * frames;
  ConstMatMap<S> dz(dout, s.out_c, pixels);
  ConstMatMap<S> cols(cols_.data(), taps, pixels);
  RowMatMap<S> dw(dparams, s.out_c, taps);
  VecMap<S> db(dparams + s.WeightCount(), s.out_c);
  dw.noalias() += dz * cols.transpose();
  db += dz.rowwise().sum();
  if (din == nullptr) return;
  assert(dcols_.size() >= static_cast<std::size_t>(taps) * pixels);
  ConstRowMatMap<S> w(params, s.out_c, taps);
  MatMap<S> dcols(dcols_.data(), taps, pixels);
  dcols.noalias() = w.transpose() * dz;
  // col2im: scatter-add every tap back onto the input pixel it read.
  std::fill(din, din + static_cast<std::size_t>(frames) * s.in_side * s.in_side * s.in_c, S(0));
  ForEachTap<S>(s, frames, din, static_cast<const S*>(dcols_.data()), [&](const S* col, S* px) {
    if (px != nullptr) {
      for (int c = 0; c < s.in_c; ++c) px[c] += col[c];
    }
  });
}

template class Conv2d<float>;
template class Conv2d<double>;

}  // namespace bc::nn
