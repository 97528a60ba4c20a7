#include "engine/nn/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace bc::nn {
namespace {

// std::mt19937_64's default seed (5489) and the output the standard fixes for
// its 10000th draw ([rand.predef]).
constexpr std::uint64_t kDefaultSeed = 5489;
constexpr std::uint64_t kTenThousandth = 9981545732273789042ULL;

TEST(NnRng, UniformIsTheTop53BitsOfTheStandardsTenThousandthOutput) {
  Rng rng(kDefaultSeed);
  for (int i = 1; i < 10000; ++i) rng.Uniform();
  const double by_hand = static_cast<double>(kTenThousandth >> 11) / 9007199254740992.0;  // 2^53
  EXPECT_EQ(rng.Uniform(), by_hand);
}

// Golden first draws for seed 42. They change only if the algorithms in
// rng.hpp change, and then every stored seed names a different demo.
TEST(NnRng, GoldenFirstDrawsForSeed42) {
  {
    Rng rng(42);
    EXPECT_EQ(rng.Uniform(), 0.75515553295453897);
    EXPECT_EQ(rng.Uniform(), 0.63903139385469743);
    EXPECT_EQ(rng.Uniform(), 0.7521452007480266);
  }
  {
    Rng rng(42);
    EXPECT_EQ(rng.Uniform(-2.0, 3.0), 1.7757776647726948);
  }
  {
    Rng rng(42);
    std::vector<std::int64_t> dice;
    for (int i = 0; i < 8; ++i) dice.push_back(rng.UniformInt(1, 6));
    EXPECT_EQ(dice, (std::vector<std::int64_t>{1, 3, 5, 1, 6, 3, 5, 1}));
  }
  {
    Rng rng(42);
    EXPECT_EQ(rng.Normal(0.0, 1.0), 1.2938204232729367);
    EXPECT_EQ(rng.Normal(0.0, 1.0), 0.39797739618378858);
    EXPECT_EQ(rng.Normal(0.0, 1.0), 1.1185550524574781);
  }
  {
    Rng rng(42);
    EXPECT_EQ(rng.Normal(10.0, 2.0), 12.587640846545874);
  }
}

// The same draws recomputed from the engine's raw outputs, following the
// algorithms spelled out in rng.hpp.
TEST(NnRng, DrawsFollowTheDocumentedAlgorithms) {
  std::mt19937_64 raw(42);
  const std::uint64_t x1 = raw(), x2 = raw();
  EXPECT_EQ(x1, 13930160852258120406ULL);  // fixed by the standard's engine definition
  Rng dice(42);
  EXPECT_EQ(dice.UniformInt(1, 6), static_cast<std::int64_t>(1 + x1 % 6));
  const double u = 2.0 * (static_cast<double>(x1 >> 11) * 0x1.0p-53) - 1.0;
  const double v = 2.0 * (static_cast<double>(x2 >> 11) * 0x1.0p-53) - 1.0;
  const double q = std::fma(u, u, v * v);
  ASSERT_LT(q, 1.0);  // the first pair is accepted for this seed
  Rng normal(42);
  EXPECT_EQ(normal.Normal(0.0, 1.0), u * std::sqrt(-2.0 * std::log(q) / q));
}

TEST(NnRng, UniformStaysInRangeWithTheRightMeanAndVariance) {
  Rng rng(7);
  constexpr int kDraws = 200000;
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.Uniform(-1.0, 3.0);
    ASSERT_GE(x, -1.0);
    ASSERT_LT(x, 3.0);
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / kDraws;
  const double var = sum_sq / kDraws - mean * mean;
  EXPECT_NEAR(mean, 1.0, 0.02);         // sd of the mean: 1.15 / sqrt(2e5) = 0.0026
  EXPECT_NEAR(var, 16.0 / 12.0, 0.02);  // (hi - lo)^2 / 12
}

TEST(NnRng, UniformIntReachesBothEndsAndNothingOutside) {
  Rng rng(11);
  std::vector<int> counts(5, 0);
  constexpr int kDraws = 100000;
  for (int i = 0; i < kDraws; ++i) {
    const std::int64_t k = rng.UniformInt(-2, 2);
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    ++counts[static_cast<std::size_t>(k + 2)];
  }
  for (int c : counts) EXPECT_NEAR(c, kDraws / 5, 600);  // sd ~126
  Rng one(3);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(one.UniformInt(9, 9), 9);
}

TEST(NnRng, UniformIntCoversTheWholeInt64Range) {
  Rng rng(5);
  bool negative = false, positive = false;
  for (int i = 0; i < 64; ++i) {
    const std::int64_t k = rng.UniformInt(INT64_MIN, INT64_MAX);
    negative |= k < 0;
    positive |= k > 0;
  }
  EXPECT_TRUE(negative && positive);
}

TEST(NnRng, NormalHasTheRequestedMeanAndSpread) {
  Rng rng(13);
  constexpr int kDraws = 200000;
  double sum = 0, sum_sq = 0;
  int within_one_sd = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.Normal(5.0, 2.0);
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum_sq += x * x;
    within_one_sd += std::abs(x - 5.0) < 2.0;
  }
  const double mean = sum / kDraws;
  const double var = sum_sq / kDraws - mean * mean;
  EXPECT_NEAR(mean, 5.0, 0.02);  // sd of the mean: 2 / sqrt(2e5) = 0.0045
  EXPECT_NEAR(var, 4.0, 0.06);   // sd of the variance: 4 sqrt(2 / 2e5) = 0.013
  EXPECT_NEAR(within_one_sd / static_cast<double>(kDraws), 0.6827, 0.005);
}

}  // namespace
}  // namespace bc::nn
