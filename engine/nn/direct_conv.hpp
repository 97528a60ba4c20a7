#pragma once
// Convolutions computed directly, without im2col or col2im. The station's
// layers are products with few output rows (16-64 channels) and few taps
// (75-576), where a GEMM spends as long packing im2col's columns (75 x 1024
// floats a frame for conv1) as multiplying them, and col2im scatters the
// input gradient back one tap at a time. Here the activation's layout
// ([channels] contiguous per pixel) is the vector: one vector register holds
// 16 channels of a pixel (two or four registers on narrower ISAs), and each
// step is one fused multiply-add of 16 weights by one broadcast value, for a
// row of pixels whose sums stay in registers.
//
//   forward     z[p, o]    = b[o] + sum_t W^T[t, o] * x_t(p)
//   weights     dW^T[t, o] += sum_p dz[p, o] * x_t(p)
//   input       dx[i, c]   = sum_{(p, tap) reading i} sum_o W[o, tap, c] * dz[p, o]
//
// x_t(p) reads a zero-padded copy of the frame, and the input gradient a
// zero-padded copy of dz, so there are no border cases. Every sum runs in a
// fixed order (taps, output channels, pixels and frames in order), so results
// do not depend on threads. Internal to conv2d.cpp.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "engine/nn/conv2d.hpp"

namespace bc::nn::direct {

#if defined(__AVX512F__)
inline constexpr int kVecBytes = 64, kRegisters = 32;
#elif defined(__AVX__)
inline constexpr int kVecBytes = 32, kRegisters = 16;
#else
inline constexpr int kVecBytes = 16, kRegisters = 16;
#endif
/// Output channels computed together: one pass of the kernels.
inline constexpr int kGroup = 16;

typedef float VecF __attribute__((vector_size(kVecBytes)));
typedef double VecD __attribute__((vector_size(kVecBytes)));
template <typename S>
struct VecOf;
template <>
struct VecOf<float> {
  using type = VecF;
};
template <>
struct VecOf<double> {
  using type = VecD;
};

/// a * b + c, fused where the ISA has it (ISO C++ mode does not contract).
inline VecF Fma(VecF a, VecF b, VecF c) {
#if defined(__AVX512F__)
  return _mm512_fmadd_ps(a, b, c);
#elif defined(__FMA__)
  return _mm256_fmadd_ps(a, b, c);
#else
  return a * b + c;
#endif
}
inline VecD Fma(VecD a, VecD b, VecD c) {
#if defined(__AVX512F__)
  return _mm512_fmadd_pd(a, b, c);
#elif defined(__FMA__)
  return _mm256_fmadd_pd(a, b, c);
#else
  return a * b + c;
#endif
}

template <typename V, typename S>
inline V Load(const S* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <typename V, typename S>
inline void Store(S* p, V v) {
  std::memcpy(p, &v, sizeof v);
}
/// Every lane = s (one broadcast; a per-lane loop would be one per lane).
template <typename V>
inline V Splat(float s) {
#if defined(__AVX512F__)
  return _mm512_set1_ps(s);
#elif defined(__AVX__)
  return _mm256_set1_ps(s);
#elif defined(__SSE2__)
  return _mm_set1_ps(s);
#else
  return VecF{} + s;
#endif
}
template <typename V>
inline V Splat(double s) {
#if defined(__AVX512F__)
  return _mm512_set1_pd(s);
#elif defined(__AVX__)
  return _mm256_set1_pd(s);
#elif defined(__SSE2__)
  return _mm_set1_pd(s);
#else
  return VecD{} + s;
#endif
}

template <typename S>
struct Widths {
  static constexpr int kLanes = kVecBytes / int(sizeof(S));
  static constexpr int kVecs = kGroup / kLanes;  ///< vectors per pixel's group
  /// Pixels a forward block keeps in flight: half the registers hold sums.
  static constexpr int kPixels = std::max(1, (kRegisters / 2) / kVecs);
  /// Taps a backward pass keeps in flight, leaving room for dz.
  static constexpr int kTaps = std::min(16, std::max(1, (kRegisters - 2 * kVecs) / kVecs));
};

/// True when the direct kernels can compute this layer, and gain: out_c in
/// groups of 16, and at least 64 output pixels a frame. Below that (conv4's
/// 4x4) the weight gradient would read and write the whole dW^T (576 x 64
/// for conv4) for every frame's few pixels, and one GEMM over the batch's
/// columns (576 deep) is the faster product.
inline bool Supports(const ConvShape& s) {
  return s.out_c % kGroup == 0 && s.OutSide() * s.OutSide() >= 64;
}

/// Padded image side: the frame plus `pad` zeros on each side.
inline int PaddedSide(const ConvShape& s) { return s.in_side + 2 * s.pad; }

/// x = byte / 255 into the interior of `xpad` [PaddedSide^2 * in_c]; the
/// border stays as it was (zero, written once by the caller).
template <typename S>
void PadFromBytes(const ConvShape& s, const std::uint8_t* bytes, S* xpad) {
  const int ps = PaddedSide(s), c = s.in_c;
  for (int y = 0; y < s.in_side; ++y) {
    const std::uint8_t* src = bytes + std::size_t(y) * s.in_side * c;
    S* dst = xpad + (std::size_t(y + s.pad) * ps + s.pad) * c;
    for (int k = 0; k < s.in_side * c; ++k) dst[k] = S(src[k]) / S(255);
  }
}

/// The same from an activation [in_side^2, in_c].
template <typename S>
void Pad(const ConvShape& s, const S* x, S* xpad) {
  const int ps = PaddedSide(s), c = s.in_c;
  for (int y = 0; y < s.in_side; ++y) {
    std::copy_n(x + std::size_t(y) * s.in_side * c, std::size_t(s.in_side) * c,
                xpad + (std::size_t(y + s.pad) * ps + s.pad) * c);
  }
}

/// floor(a / b) for b > 0.
inline int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

/// The output rows (and columns) an input pixel's gradient can read,
/// [first, first + count): dz is padded to them with zeros.
struct DzRange {
  int first = 0, count = 0;
};
inline DzRange DzRangeOf(const ConvShape& s) {
  const int first = FloorDiv(s.pad - (s.k - 1), s.stride);
  const int last = FloorDiv(s.in_side - 1 + s.pad, s.stride);
  return {first, last - first + 1};
}

/// dz [out_side^2, out_c] into the interior of `dzpad` [count^2 * out_c].
template <typename S>
void PadDz(const ConvShape& s, const S* dz, S* dzpad) {
  const DzRange r = DzRangeOf(s);
  const int os = s.OutSide(), c = s.out_c;
  for (int y = 0; y < os; ++y) {
    std::copy_n(dz + std::size_t(y) * os * c, std::size_t(os) * c,
                dzpad + (std::size_t(y - r.first) * r.count - r.first) * c);
  }
}

/// wt [taps, out_c] = W^T from the row-major weight W [out_c, taps].
template <typename S>
void TransposeWeights(const ConvShape& s, const S* w, S* wt) {
  const int taps = s.Taps();
  for (int o = 0; o < s.out_c; ++o)
    for (int t = 0; t < taps; ++t) wt[std::size_t(t) * s.out_c + o] = w[std::size_t(o) * taps + t];
}

// P output pixels (ox0 .. ox0 + P - 1 of row oy) of G channel groups from g.
template <typename S, int P, int G>
inline void ForwardPixels(const ConvShape& s, const S* xpad, const S* wt, const S* b, int g, int oy,
                          int ox0, bool relu, S* out) {
  using V = typename VecOf<S>::type;
  constexpr int L = Widths<S>::kLanes, CV = G * Widths<S>::kVecs;
  const int ps = PaddedSide(s), row_taps = s.k * s.in_c, step = s.stride * s.in_c;
  V acc[P][CV];
  for (int cv = 0; cv < CV; ++cv) {
    const V bias = Load<V>(b + g * kGroup + cv * L);
    for (int p = 0; p < P; ++p) acc[p][cv] = bias;
  }
  for (int ky = 0; ky < s.k; ++ky) {
    const S* row =
        xpad + (std::size_t(oy * s.stride + ky) * ps + std::size_t(ox0) * s.stride) * s.in_c;
    const S* w = wt + std::size_t(ky) * row_taps * s.out_c + g * kGroup;
    for (int j = 0; j < row_taps; ++j, w += s.out_c) {
      V wv[CV];
      for (int cv = 0; cv < CV; ++cv) wv[cv] = Load<V>(w + cv * L);
#pragma GCC unroll 16
      for (int p = 0; p < P; ++p) {
        const V x = Splat<V>(row[p * step + j]);
        for (int cv = 0; cv < CV; ++cv) acc[p][cv] = Fma(wv[cv], x, acc[p][cv]);
      }
    }
  }
  const V zero = Splat<V>(S(0));
  const int os = s.OutSide();
  for (int p = 0; p < P; ++p) {
    S* z = out + (std::size_t(oy) * os + ox0 + p) * s.out_c + g * kGroup;
    for (int cv = 0; cv < CV; ++cv) {
      V v = acc[p][cv];
      if (relu) v = v < zero ? zero : v;  // std::max(v, 0): a NaN stays NaN
      Store(z + cv * L, v);
    }
  }
}

// Kernel<S, n, G> for n = 1 .. N, by n - 1: a row's last few pixels (or
// taps) get a kernel of their own width rather than one at a time.
template <template <typename, int, int> class K, typename S, int G, std::size_t... I>
constexpr auto KernelTable(std::index_sequence<I...>) {
  return std::array{&K<S, int(I) + 1, G>::Run...};
}
template <template <typename, int, int> class K, typename S, int N, int G = 1>
inline constexpr auto kKernels = KernelTable<K, S, G>(std::make_index_sequence<N>{});

/// Channel groups a kernel takes at once, of `groups`, for rows of `rows`
/// pixels: a short row (conv3's 8, conv4's 4) fills the registers with more
/// channels instead, so there are always enough independent sums in flight.
template <typename S>
int GroupsAtOnce(int groups, int rows) {
  const int fit = Widths<S>::kPixels / std::min(rows, Widths<S>::kPixels);
  for (int g : {4, 2}) {
    if (g <= fit && groups % g == 0) return g;
  }
  return 1;
}

/// Runs f(std::integral_constant<int, G>) for G = GroupsAtOnce's choice.
template <typename S, typename F>
void WithGroups(int groups, int rows, F f) {
  switch (GroupsAtOnce<S>(groups, rows)) {
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    default:
      return f(std::integral_constant<int, 1>{});
  }
}

template <typename S, int P, int G>
struct ForwardKernel {
  static void Run(const ConvShape& s, const S* xpad, const S* wt, const S* b, int g, int oy,
                  int ox0, bool relu, S* out) {
    ForwardPixels<S, P, G>(s, xpad, wt, b, g, oy, ox0, relu, out);
  }
};

/// One frame: out [out_side^2, out_c] (pixel-major, as Conv2d's layout).
template <typename S>
void Forward(const ConvShape& s, const S* xpad, const S* wt, const S* b, bool relu, S* out) {
  const int os = s.OutSide();
  WithGroups<S>(s.out_c / kGroup, os, [&](auto groups) {
    constexpr int G = decltype(groups)::value, P = Widths<S>::kPixels / G;
    for (int g = 0; g < s.out_c / kGroup; g += G) {
      for (int oy = 0; oy < os; ++oy) {
        for (int ox = 0; ox < os; ox += P) {
          kKernels<ForwardKernel, S, P, G>[std::min(P, os - ox) - 1](s, xpad, wt, b, g, oy, ox,
                                                                     relu, out);
        }
      }
    }
  });
}

// The input gradient of P input pixels ix = stride * (m0 + p) + r of row iy
// (one column class r), channel group g of in_c. Every pixel of a class reads
// the same kernel columns kx, at output columns m + dx.
struct Taps {
  int n = 0;
  int tap[4] = {}, d[4] = {};  // kernel index, output offset
};
template <typename S, int P, int G>
struct InputKernel {
  static void Run(const ConvShape& s, const S* w, const S* dzpad, const Taps& ky, const Taps& kx,
                  int g, int iy, int r, int m0, const S* mask, S* din) {
    using V = typename VecOf<S>::type;
    constexpr int L = Widths<S>::kLanes, CV = G * Widths<S>::kVecs;
    const DzRange range = DzRangeOf(s);
    const int taps = s.Taps(), oc = s.out_c;
    V acc[P][CV];
    for (int p = 0; p < P; ++p)
      for (int cv = 0; cv < CV; ++cv) acc[p][cv] = Splat<V>(S(0));
    for (int a = 0; a < ky.n; ++a) {
      for (int c = 0; c < kx.n; ++c) {
        const S* wk = w + std::size_t(ky.tap[a] * s.k + kx.tap[c]) * s.in_c + g * kGroup;
        const S* dzr =
            dzpad +
            (std::size_t(ky.d[a] - range.first) * range.count + (m0 + kx.d[c] - range.first)) * oc;
        for (int o = 0; o < oc; ++o, wk += taps) {
          V wv[CV];
          for (int cv = 0; cv < CV; ++cv) wv[cv] = Load<V>(wk + cv * L);
#pragma GCC unroll 16
          for (int p = 0; p < P; ++p) {
            const V x = Splat<V>(dzr[p * oc + o]);
            for (int cv = 0; cv < CV; ++cv) acc[p][cv] = Fma(wv[cv], x, acc[p][cv]);
          }
        }
      }
    }
    const V zero = Splat<V>(S(0));
    for (int p = 0; p < P; ++p) {
      const std::size_t at =
          (std::size_t(iy) * s.in_side + s.stride * (m0 + p) + r) * s.in_c + g * kGroup;
      for (int cv = 0; cv < CV; ++cv) {
        V v = acc[p][cv];
        if (mask != nullptr) v = Load<V>(mask + at + cv * L) <= zero ? zero : v;
        Store(din + at + cv * L, v);
      }
    }
  }
};

/// The kernel taps t of [0, k) whose input offset i + pad - t is a multiple
/// of the stride, with the output index (i + pad - t) / stride - i0 / stride
/// for i = i0 + r, i0 a multiple of the stride (so d is relative to i0's).
inline Taps TapsFor(const ConvShape& s, int i, int i0) {
  Taps t;
  for (int k = 0; k < s.k; ++k) {
    const int off = i + s.pad - k;
    if (FloorDiv(off, s.stride) * s.stride != off) continue;
    t.tap[t.n] = k;
    t.d[t.n] = FloorDiv(off, s.stride) - i0 / s.stride;
    ++t.n;
  }
  return t;
}

/// True when the direct input gradient can compute this layer: in_c groups
/// of 16 and at most 4 taps of a kernel row reading each input pixel.
inline bool SupportsInput(const ConvShape& s) {
  return s.in_c % kGroup == 0 && (s.k + s.stride - 1) / s.stride <= 4;
}

/// One frame: din [in_side^2, in_c] = dLoss/dx (overwritten), zero where
/// mask <= 0 when mask != nullptr, from dzpad (PadDz) and W [out_c, taps].
template <typename S>
void InputGrad(const ConvShape& s, const S* w, const S* dzpad, const S* mask, S* din) {
  const int row = (s.in_side + s.stride - 1) / s.stride;  // pixels of a column class
  WithGroups<S>(s.in_c / kGroup, row, [&](auto groups) {
    constexpr int G = decltype(groups)::value, P = Widths<S>::kPixels / G;
    for (int iy = 0; iy < s.in_side; ++iy) {
      const Taps ky = TapsFor(s, iy, 0);
      for (int r = 0; r < s.stride && r < s.in_side; ++r) {
        const Taps kx = TapsFor(s, r, 0);
        const int count = (s.in_side - r + s.stride - 1) / s.stride;
        for (int g = 0; g < s.in_c / kGroup; g += G) {
          for (int m = 0; m < count; m += P) {
            kKernels<InputKernel, S, P, G>[std::min(P, count - m) - 1](s, w, dzpad, ky, kx, g, iy,
                                                                       r, m, mask, din);
          }
        }
      }
    }
  });
}

// dwt[ky row taps j0 .. j0 + T - 1, group g] += sum over the frame's pixels.
template <typename S, int T>
inline void BackwardTaps(const ConvShape& s, const S* xpad, const S* dz, int g, int ky, int j0,
                         S* dwt) {
  using V = typename VecOf<S>::type;
  constexpr int L = Widths<S>::kLanes, CV = Widths<S>::kVecs;
  const int ps = PaddedSide(s), os = s.OutSide(), step = s.stride * s.in_c;
  V acc[T][CV];
  for (int t = 0; t < T; ++t)
    for (int cv = 0; cv < CV; ++cv) acc[t][cv] = Splat<V>(S(0));
  for (int oy = 0; oy < os; ++oy) {
    const S* row = xpad + std::size_t(oy * s.stride + ky) * ps * s.in_c + j0;
    const S* d = dz + std::size_t(oy) * os * s.out_c + g * kGroup;
    for (int ox = 0; ox < os; ++ox, row += step, d += s.out_c) {
      V dv[CV];
      for (int cv = 0; cv < CV; ++cv) dv[cv] = Load<V>(d + cv * L);
#pragma GCC unroll 16
      for (int t = 0; t < T; ++t) {
        const V x = Splat<V>(row[t]);
        for (int cv = 0; cv < CV; ++cv) acc[t][cv] = Fma(dv[cv], x, acc[t][cv]);
      }
    }
  }
  const int row_taps = s.k * s.in_c;
  for (int t = 0; t < T; ++t) {
    S* w = dwt + (std::size_t(ky) * row_taps + j0 + t) * s.out_c + g * kGroup;
    for (int cv = 0; cv < CV; ++cv) Store(w + cv * L, Load<V>(w + cv * L) + acc[t][cv]);
  }
}

template <typename S, int T, int G>
struct WeightKernel {
  static void Run(const ConvShape& s, const S* xpad, const S* dz, int g, int ky, int j0, S* dwt) {
    BackwardTaps<S, T>(s, xpad, dz, g, ky, j0, dwt);
  }
};

/// One frame: dwt [taps, out_c] += the frame's dW^T, given dz [out_side^2, out_c].
template <typename S>
void BackwardWeights(const ConvShape& s, const S* xpad, const S* dz, S* dwt) {
  constexpr int T = Widths<S>::kTaps;
  const int row_taps = s.k * s.in_c;
  for (int g = 0; g < s.out_c / kGroup; ++g) {
    for (int ky = 0; ky < s.k; ++ky) {
      for (int j = 0; j < row_taps; j += T) {
        kKernels<WeightKernel, S, T>[std::min(T, row_taps - j) - 1](s, xpad, dz, g, ky, j, dwt);
      }
    }
  }
}

}  // namespace bc::nn::direct
