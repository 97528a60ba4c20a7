#pragma once
// The network's matrix products, in BLAS terms:
//
//   C (m x n) = op(A) op(B) + beta C,   op(X) = X or X^T, all column-major,
//   A is (ta ? k x m : m x k) with leading dimension lda, likewise B, C.
//
// Floats go through OpenBLAS's sgemm when the station is built with it and
// OpenBLAS picked kernels as wide as this CPU's vectors; otherwise (and for
// doubles, the gradient checks' type) through Eigen, which is compiled for
// this machine (-march=native) and needs no detection of its own. Either
// backend runs single-threaded in the calling thread: training parallelises
// over chunks itself (batch_trainer.hpp), so a product's summation order, and
// so every weight, never depends on the thread count.
#include <string>

namespace bc::nn {

/// beta is 0 (overwrite C) or 1 (accumulate into C).
template <typename S>
void Gemm(bool ta, bool tb, int m, int n, int k, const S* a, int lda, const S* b, int ldb, S beta,
          S* c, int ldc);

/// The same product through one backend, whichever is chosen (bench).
void GemmEigen(bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b,
               int ldb, float beta, float* c, int ldc);
/// False when the station was built without OpenBLAS (nothing is computed).
bool GemmOpenBlas(bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b,
                  int ldb, float beta, float* c, int ldc);

enum class VectorIsa { kNone, kSse, kAvx, kAvx2, kAvx512 };
/// "SSE", "AVX", "AVX2", "AVX-512", "none".
const char* IsaName(VectorIsa isa);
/// The widest vectors this CPU runs (cpuid).
VectorIsa CpuIsa();
/// The OpenBLAS core, by the name OPENBLAS_CORETYPE takes, whose kernels fit
/// `isa` ("SkylakeX" for AVX-512, ...); null for none.
const char* OpenBlasCoreTypeFor(VectorIsa isa);
/// The widest vectors an OpenBLAS core's kernels use, by OpenBLAS's core
/// name ("Cooperlake", "Haswell", "Prescott", ...; any case); kNone when
/// the name is not one OpenBLAS 0.3 reports for x86-64.
VectorIsa OpenBlasCoreIsa(const std::string& core);

struct GemmBackend {
  bool openblas = false;  ///< floats go through OpenBLAS
  std::string name;       ///< "openblas (Cooperlake, AVX-512)" or "eigen (AVX-512)"
  std::string why;        ///< why this one, e.g. why OpenBLAS was passed over
  std::string openblas_core;  ///< what OpenBLAS detected; empty without it
};
/// Chosen once per process, by ChooseGemmBackend on this CPU and this
/// OpenBLAS (the first call also sets OpenBLAS to one thread).
const GemmBackend& ActiveGemmBackend();
/// Whether this build names OpenBLAS's core before OpenBLAS loads, in place
/// of an OPENBLAS_CORETYPE that does not fit the CPU (not under ASan).
bool NamesOpenBlasCore();
/// The rule: OpenBLAS when linked and its core's vectors are the CPU's
/// widest (narrower ones are slower than Eigen here, wider ones would not
/// run); else Eigen. `openblas_core` empty: not linked.
GemmBackend ChooseGemmBackend(const std::string& openblas_core, VectorIsa cpu);

}  // namespace bc::nn
