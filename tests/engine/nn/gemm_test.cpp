// The GEMM every layer calls: its products against the definition, for both
// transposes, both betas and padded leading dimensions, through whichever
// backend is active and through each one by name; and the rule that picks
// the backend from OpenBLAS's core and the CPU's vectors.
#include "engine/nn/gemm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace bc::nn {
namespace {

// C = op(A) op(B) + beta C by the definition, in double.
template <typename S>
std::vector<double> Reference(bool ta, bool tb, int m, int n, int k, const std::vector<S>& a,
                              int lda, const std::vector<S>& b, int ldb, double beta,
                              const std::vector<S>& c, int ldc) {
  std::vector<double> out(c.begin(), c.end());
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      double sum = 0;
      for (int p = 0; p < k; ++p) {
        const double x = ta ? a[std::size_t(i) * lda + p] : a[std::size_t(p) * lda + i];
        const double y = tb ? b[std::size_t(p) * ldb + j] : b[std::size_t(j) * ldb + p];
        sum += x * y;
      }
      out[std::size_t(j) * ldc + i] = beta * c[std::size_t(j) * ldc + i] + sum;
    }
  }
  return out;
}

template <typename S, typename Product>
void ExpectAllShapesMatch(Product product, double tol) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool ta : {false, true}) {
    for (const bool tb : {false, true}) {
      for (const double beta : {0.0, 1.0}) {
        const int m = 17, n = 35, k = 75;  // conv1's taps; odd sizes on purpose
        const int lda = (ta ? k : m) + 3, ldb = (tb ? n : k) + 2, ldc = m + 5;
        std::vector<S> a(std::size_t(lda) * (ta ? m : k)), b(std::size_t(ldb) * (tb ? k : n));
        std::vector<S> c(std::size_t(ldc) * n);
        for (S& x : a) x = S(u(rng));
        for (S& x : b) x = S(u(rng));
        for (S& x : c) x = S(u(rng));
        const std::vector<double> want = Reference(ta, tb, m, n, k, a, lda, b, ldb, beta, c, ldc);
        product(ta, tb, m, n, k, a.data(), lda, b.data(), ldb, S(beta), c.data(), ldc);
        for (std::size_t i = 0; i < c.size(); ++i) {
          ASSERT_NEAR(c[i], want[i], tol) << "ta " << ta << " tb " << tb << " beta " << beta
                                          << " at " << i;
        }
      }
    }
  }
}

TEST(NnGemm, FloatProductsMatchTheDefinitionOnTheActiveBackend) {
  ExpectAllShapesMatch<float>(Gemm<float>, 2e-5);
}

TEST(NnGemm, DoubleProductsMatchTheDefinition) { ExpectAllShapesMatch<double>(Gemm<double>, 1e-12); }

TEST(NnGemm, EachBackendByNameMatchesTheDefinition) {
  ExpectAllShapesMatch<float>(GemmEigen, 2e-5);
  std::vector<float> one{1.0f}, out{0.0f};
  if (!GemmOpenBlas(false, false, 1, 1, 1, one.data(), 1, one.data(), 1, 0.0f, out.data(), 1)) {
    GTEST_SKIP() << "built without OpenBLAS";
  }
  ExpectAllShapesMatch<float>(
      [](bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b, int ldb,
         float beta, float* c, int ldc) {
        GemmOpenBlas(ta, tb, m, n, k, a, lda, b, ldb, beta, c, ldc);
      },
      2e-5);
}

TEST(NnGemm, AnEmptyInnerDimensionLeavesBetaTimesC) {
  std::vector<float> c{1, 2, 3, 4};
  Gemm<float>(false, false, 2, 2, 0, nullptr, 2, nullptr, 1, 1.0f, c.data(), 2);
  EXPECT_EQ(c, (std::vector<float>{1, 2, 3, 4}));
  Gemm<float>(false, false, 2, 2, 0, nullptr, 2, nullptr, 1, 0.0f, c.data(), 2);
  EXPECT_EQ(c, (std::vector<float>{0, 0, 0, 0}));
}

TEST(NnGemmBackend, OpenBlasOnlyWhenItsKernelsAreTheCpusWidest) {
  EXPECT_FALSE(ChooseGemmBackend("", VectorIsa::kAvx512).openblas);
  EXPECT_EQ(ChooseGemmBackend("", VectorIsa::kAvx2).name, "eigen (AVX2)");

  const GemmBackend old = ChooseGemmBackend("Prescott", VectorIsa::kAvx512);
  EXPECT_FALSE(old.openblas);
  EXPECT_EQ(old.why, "OpenBLAS chose Prescott (SSE kernels) on an AVX-512 CPU");
  EXPECT_FALSE(ChooseGemmBackend("Haswell", VectorIsa::kAvx512).openblas);
  EXPECT_FALSE(ChooseGemmBackend("Unknown", VectorIsa::kAvx2).openblas);

  const GemmBackend cooper = ChooseGemmBackend("Cooperlake", VectorIsa::kAvx512);
  EXPECT_TRUE(cooper.openblas);
  EXPECT_EQ(cooper.name, "openblas (Cooperlake, AVX-512)");
  EXPECT_TRUE(ChooseGemmBackend("Haswell", VectorIsa::kAvx2).openblas);
  EXPECT_TRUE(ChooseGemmBackend("zen", VectorIsa::kAvx2).openblas);  // any case
  EXPECT_FALSE(ChooseGemmBackend("SkylakeX", VectorIsa::kAvx2).openblas);  // would not run
}

TEST(NnGemmBackend, TheActiveOneFollowsTheRuleOnThisMachine) {
  const GemmBackend& active = ActiveGemmBackend();
  const GemmBackend again = ChooseGemmBackend(active.openblas_core, CpuIsa());
  EXPECT_EQ(active.openblas, again.openblas);
  EXPECT_EQ(active.name, again.name);
  EXPECT_FALSE(active.why.empty());
}

}  // namespace
}  // namespace bc::nn
