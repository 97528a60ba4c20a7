#pragma once
// A locally seeded random source whose sequence is the same on every standard
// library: std::mt19937_64's output is fixed by the standard, the
// distributions here are our own (std's distributions are not portable).
// Training draws (shuffles, initial weights) and the simulator's scenes,
// demos and sensor noise all come from here, so a stored seed names the same
// result wherever it is replayed.
//
// Each draw consumes raw 64-bit engine outputs x1, x2, ... as follows:
//   Uniform()        (x1 >> 11) * 2^-53                        one output
//   Uniform(lo, hi)  fma(hi - lo, Uniform(), lo)
//   Below(n)         x % n for the first x < 2^64-1 - (2^64-1) % n
//   UniformInt(l,h)  l + Below(h - l + 1)
//   Normal(m, s)     Marsaglia's polar method: u = Uniform(-1, 1),
//                    v = Uniform(-1, 1) until 0 < q = fma(u, u, v * v) < 1,
//                    then fma(s, u * sqrt(-2 ln q / q), m); the second value
//                    of the pair is dropped, so no state is carried over.
// The fused multiply-adds are spelled out because the compiler may otherwise
// fuse or not depending on the target CPU (-march=native), which would change
// the last bit of a draw from machine to machine. Normal() goes through
// std::log, so bit-equality there also needs a correctly rounded log
// (glibc's is).
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace bc::nn {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return std::fma(hi - lo, Uniform(), lo); }
  /// Uniform integer in [0, n), n > 0 (rejection sampling, unbiased).
  std::uint64_t Below(std::uint64_t n) {
    const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
    std::uint64_t x = engine_();
    while (x >= limit) x = engine_();
    return x % n;
  }
  /// Uniform integer in [lo, hi], both ends included, lo <= hi (unbiased).
  std::int64_t UniformInt(std::int64_t lo, std::int64_t hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
    const std::uint64_t draw = span == ~std::uint64_t{0} ? engine_() : Below(span + 1);
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + draw);
  }
  /// Gaussian with mean `mean` and standard deviation `sigma` (polar method).
  double Normal(double mean, double sigma) {
    double u = 0.0, v = 0.0, q = 0.0;
    do {
      u = Uniform(-1.0, 1.0);
      v = Uniform(-1.0, 1.0);
      q = std::fma(u, u, v * v);
    } while (q >= 1.0 || q == 0.0);
    return std::fma(sigma, u * std::sqrt(-2.0 * std::log(q) / q), mean);
  }
  /// Fisher-Yates shuffle.
  template <typename T>
  void Shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[Below(i)]);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace bc::nn
