#include "engine/nn/gemm.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>
#include <string_view>
#include <type_traits>
#include <utility>

#ifdef BCSTATION_OPENBLAS
#include <cblas.h>

extern "C" {
char* openblas_get_corename(void);
void openblas_set_num_threads(int num_threads);
}
#endif

namespace bc::nn {

namespace {

// Each vector width: its name, and the OPENBLAS_CORETYPE entry naming the
// OpenBLAS core whose kernels fit it (the value follows kCoreTypeVar).
struct IsaRow {
  VectorIsa isa;
  const char* name;
  const char* coretype_entry;
};
constexpr std::string_view kCoreTypeVar = "OPENBLAS_CORETYPE=";
constexpr std::array<IsaRow, 4> kIsas{{
    {VectorIsa::kAvx512, "AVX-512", "OPENBLAS_CORETYPE=SkylakeX"},
    {VectorIsa::kAvx2, "AVX2", "OPENBLAS_CORETYPE=Haswell"},
    {VectorIsa::kAvx, "AVX", "OPENBLAS_CORETYPE=Sandybridge"},
    {VectorIsa::kSse, "SSE", "OPENBLAS_CORETYPE=Nehalem"},
}};
const IsaRow* FindIsa(VectorIsa isa) {
  for (const IsaRow& r : kIsas) {
    if (r.isa == isa) return &r;
  }
  return nullptr;
}

#ifdef BCSTATION_OPENBLAS
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BC_GEMM_NO_PREINIT 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define BC_GEMM_NO_PREINIT 1
#endif

// What the station told OpenBLAS before it loaded (null: nothing), and the
// value it replaced (empty: none).
const char* g_coretype_set = nullptr;
char g_coretype_replaced[32] = "";

#ifndef BC_GEMM_NO_PREINIT
// OpenBLAS (Debian's, built for every x86-64 core) picks its kernels once, in
// its own initialiser, from OPENBLAS_CORETYPE or else cpuid. An environment
// may name a core whose kernels do not fit this CPU (OPENBLAS_CORETYPE=Haswell,
// AVX2, on an AVX-512 AMD EPYC here; or a wider one, which would not run).
// An executable's .preinit_array runs before any shared library's
// initialiser, so the station puts the core that fits this CPU's vectors in
// that variable's place there. It can only replace the entry, not add one:
// libc's own initialiser, which runs later, resets the environment to this
// array. Without the variable OpenBLAS detects the CPU itself, and where its
// detection falls short ChooseGemmBackend falls back to Eigen. Not under
// AddressSanitizer, whose own start-up runs from .preinit_array too.
void NameOpenBlasCore(int, char**, char** env) {
  const VectorIsa cpu = CpuIsa();
  const IsaRow* fits = FindIsa(cpu);
  if (fits == nullptr || env == nullptr) return;
  for (char** e = env; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    if (entry.substr(0, kCoreTypeVar.size()) != kCoreTypeVar) continue;
    const std::string_view had = entry.substr(kCoreTypeVar.size());
    if (OpenBlasCoreIsa(std::string(had)) == cpu) return;  // fits: it stands
    const std::size_t n = std::min(had.size(), sizeof g_coretype_replaced - 1);
    had.copy(g_coretype_replaced, n);
    g_coretype_replaced[n] = '\0';
    *e = const_cast<char*>(fits->coretype_entry);  // a static string: it outlives the process
    g_coretype_set = fits->coretype_entry + kCoreTypeVar.size();
    return;
  }
}
__attribute__((section(".preinit_array"),
               used)) void (*const kNameOpenBlasCore)(int, char**, char**) = NameOpenBlasCore;
#endif
#endif

template <typename S>
using Strided =
    Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>, 0, Eigen::OuterStride<>>;
template <typename S>
using StridedOut =
    Eigen::Map<Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>, 0, Eigen::OuterStride<>>;

template <typename S>
void EigenGemm(bool ta, bool tb, int m, int n, int k, const S* a, int lda, const S* b, int ldb,
               S beta, S* c, int ldc) {
  const Strided<S> am(a, ta ? k : m, ta ? m : k, Eigen::OuterStride<>(lda));
  const Strided<S> bm(b, tb ? n : k, tb ? k : n, Eigen::OuterStride<>(ldb));
  StridedOut<S> cm(c, m, n, Eigen::OuterStride<>(ldc));
  const auto run = [&](const auto& x, const auto& y) {
    if (beta == S(0)) {
      cm.noalias() = x * y;
    } else {
      cm.noalias() += x * y;
    }
  };
  if (ta && tb) {
    run(am.transpose(), bm.transpose());
  } else if (ta) {
    run(am.transpose(), bm);
  } else if (tb) {
    run(am, bm.transpose());
  } else {
    run(am, bm);
  }
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

}  // namespace

void GemmEigen(bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b,
               int ldb, float beta, float* c, int ldc) {
  EigenGemm<float>(ta, tb, m, n, k, a, lda, b, ldb, beta, c, ldc);
}

bool GemmOpenBlas(bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b,
                  int ldb, float beta, float* c, int ldc) {
#ifdef BCSTATION_OPENBLAS
  cblas_sgemm(CblasColMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, m, n,
              k, 1.0f, a, lda, b, ldb, beta, c, ldc);
  return true;
#else
  (void)ta, (void)tb, (void)m, (void)n, (void)k, (void)a, (void)lda, (void)b, (void)ldb;
  (void)beta, (void)c, (void)ldc;
  return false;
#endif
}

template <typename S>
void Gemm(bool ta, bool tb, int m, int n, int k, const S* a, int lda, const S* b, int ldb, S beta,
          S* c, int ldc) {
  if (m == 0 || n == 0) return;
  if (k == 0) {  // BLAS: C = beta C
    if (beta == S(0)) StridedOut<S>(c, m, n, Eigen::OuterStride<>(ldc)).setZero();
    return;
  }
  if constexpr (std::is_same_v<S, float>) {
    if (ActiveGemmBackend().openblas) {
      GemmOpenBlas(ta, tb, m, n, k, a, lda, b, ldb, beta, c, ldc);
      return;
    }
  }
  EigenGemm<S>(ta, tb, m, n, k, a, lda, b, ldb, beta, c, ldc);
}

template void Gemm<float>(bool, bool, int, int, int, const float*, int, const float*, int, float,
                          float*, int);
template void Gemm<double>(bool, bool, int, int, int, const double*, int, const double*, int,
                           double, double*, int);

const char* IsaName(VectorIsa isa) {
  const IsaRow* r = FindIsa(isa);
  return r != nullptr ? r->name : "none";
}

const char* OpenBlasCoreTypeFor(VectorIsa isa) {
  const IsaRow* r = FindIsa(isa);
  return r != nullptr ? r->coretype_entry + kCoreTypeVar.size() : nullptr;
}

VectorIsa CpuIsa() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();  // safe before libgcc's own initialiser has run
  // AVX-512 as OpenBLAS's SkylakeX kernels and Eigen's packets use it.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl")) {
    return VectorIsa::kAvx512;
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return VectorIsa::kAvx2;
  if (__builtin_cpu_supports("avx")) return VectorIsa::kAvx;
  if (__builtin_cpu_supports("sse2")) return VectorIsa::kSse;
#endif
  return VectorIsa::kNone;
}

VectorIsa OpenBlasCoreIsa(const std::string& core) {
  // OpenBLAS 0.3's x86-64 core names (driver/others/dynamic.c), by the
  // widest vectors their single-precision kernels use.
  static const std::array<std::pair<std::string_view, VectorIsa>, 26> kCores{{
      {"sapphirerapids", VectorIsa::kAvx512},
      {"cooperlake", VectorIsa::kAvx512},
      {"skylakex", VectorIsa::kAvx512},
      {"haswell", VectorIsa::kAvx2},
      {"zen", VectorIsa::kAvx2},
      {"excavator", VectorIsa::kAvx2},
      {"steamroller", VectorIsa::kAvx},
      {"piledriver", VectorIsa::kAvx},
      {"bulldozer", VectorIsa::kAvx},
      {"sandybridge", VectorIsa::kAvx},
      {"nehalem", VectorIsa::kSse},
      {"dunnington", VectorIsa::kSse},
      {"penryn", VectorIsa::kSse},
      {"core2", VectorIsa::kSse},
      {"atom", VectorIsa::kSse},
      {"banias", VectorIsa::kSse},
      {"prescott", VectorIsa::kSse},
      {"northwood", VectorIsa::kSse},
      {"coppermine", VectorIsa::kSse},
      {"katmai", VectorIsa::kSse},
      {"athlon", VectorIsa::kSse},
      {"opteron", VectorIsa::kSse},
      {"opteron_sse3", VectorIsa::kSse},
      {"barcelona", VectorIsa::kSse},
      {"nano", VectorIsa::kSse},
      {"bobcat", VectorIsa::kSse},
  }};
  const std::string name = Lower(core);
  for (const auto& [n, isa] : kCores) {
    if (name == n) return isa;
  }
  return VectorIsa::kNone;
}

bool NamesOpenBlasCore() {
#if defined(BCSTATION_OPENBLAS) && !defined(BC_GEMM_NO_PREINIT)
  return true;
#else
  return false;
#endif
}

GemmBackend ChooseGemmBackend(const std::string& openblas_core, VectorIsa cpu) {
  GemmBackend b;
  b.openblas_core = openblas_core;
  const std::string eigen = std::string("eigen (") + IsaName(cpu) + ")";
  if (openblas_core.empty()) {
    b.name = eigen;
    b.why = "built without OpenBLAS";
    return b;
  }
  const VectorIsa core = OpenBlasCoreIsa(openblas_core);
  if (core != cpu) {
    // OpenBLAS reads its core only from cpuid or OPENBLAS_CORETYPE, before
    // main: a CPU it does not know gets an old core's kernels (Eigen,
    // compiled for this machine, is then the faster path), and a named core
    // wider than the CPU would not run at all.
    b.name = eigen;
    b.why = "OpenBLAS chose " + openblas_core + " (" + IsaName(core) + " kernels) on an " +
            IsaName(cpu) + " CPU";
    return b;
  }
  b.openblas = true;
  b.name = "openblas (" + openblas_core + ", " + IsaName(core) + ")";
  b.why = std::string("OpenBLAS's kernels match the CPU's ") + IsaName(cpu) + " vectors";
  return b;
}

const GemmBackend& ActiveGemmBackend() {
  static const GemmBackend backend = [] {
    std::string core;
#ifdef BCSTATION_OPENBLAS
    openblas_set_num_threads(1);  // chunks are the station's threads (see gemm.hpp)
    const char* name = openblas_get_corename();
    core = name != nullptr && *name != '\0' ? name : "unknown";
#endif
    GemmBackend b = ChooseGemmBackend(core, CpuIsa());
    // BCSTATION_GEMM=eigen: Eigen whatever OpenBLAS offers (to compare the two).
    if (const char* force = std::getenv("BCSTATION_GEMM");
        force != nullptr && std::string_view(force) == "eigen" && b.openblas) {
      b.openblas = false;
      b.name = std::string("eigen (") + IsaName(CpuIsa()) + ")";
      b.why = "BCSTATION_GEMM=eigen";
      return b;
    }
#ifdef BCSTATION_OPENBLAS
    if (g_coretype_set != nullptr) {
      b.why += std::string(" (the station set OPENBLAS_CORETYPE=") + g_coretype_set +
               " before OpenBLAS loaded" +
               (g_coretype_replaced[0] != '\0'
                    ? std::string(", in place of ") + g_coretype_replaced + " from the environment"
                    : std::string()) +
               ")";
    } else if (const char* user = std::getenv("OPENBLAS_CORETYPE")) {
      b.why += std::string(" (OPENBLAS_CORETYPE=") + user + " from the environment)";
    }
#endif
    return b;
  }();
  return backend;
}

}  // namespace bc::nn
