#include "cemsac/util/blas.hpp"

#include <cblas.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

// OpenBLAS extensions; declared here so that the build does not depend on which cblas.h the
// Debian alternatives system points at (netlib's lacks them). Linking needs libopenblas.
extern "C" {
void openblas_set_num_threads(int num_threads);
int openblas_get_num_threads(void);
char* openblas_get_corename(void);
}

namespace cemsac::util::blas {
namespace {
CBLAS_TRANSPOSE cblasTrans(Trans t) { return t == Trans::kNo ? CblasNoTrans : CblasTrans; }

// The core runs OpenBLAS single-threaded, in every process that links it: its own threads
// (util/thread_team.hpp) split a batch, and an OpenBLAS pool would spin against them. OpenBLAS
// has one pool per process and no per-call thread count (0.3.21), so the rule is set once, here,
// when the library loads (after OpenBLAS's own initialisation, which the dynamic loader runs
// first), and not by whichever network happens to be built first.
const bool kSingleThreaded = [] {
  openblas_set_num_threads(1);
  return true;
}();
}  // namespace

template <>
void gemm<float>(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
                 float beta, float* c, int ldc) {
  cblas_sgemm(CblasRowMajor, cblasTrans(ta), cblasTrans(tb), m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

template <>
void gemm<double>(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b,
                  int ldb, double beta, double* c, int ldc) {
  cblas_dgemm(CblasRowMajor, cblasTrans(ta), cblasTrans(tb), m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

template <>
void gemv<float>(Trans ta, int m, int n, float alpha, const float* a, int lda, const float* x, float beta, float* y) {
  cblas_sgemv(CblasRowMajor, cblasTrans(ta), m, n, alpha, a, lda, x, 1, beta, y, 1);
}

template <>
void gemv<double>(Trans ta, int m, int n, double alpha, const double* a, int lda, const double* x, double beta,
                  double* y) {
  cblas_dgemv(CblasRowMajor, cblasTrans(ta), m, n, alpha, a, lda, x, 1, beta, y, 1);
}

std::string checkSgemm(SgemmFn fn, double tol, double tol_per_term, const char* what) {
  struct Case {
    Trans ta, tb;
    int m, n, k;
    float alpha, beta;
  };
  const Case cases[] = {
      {Trans::kNo, Trans::kNo, 37, 29, 11, 1.0f, 0.0f},    {Trans::kNo, Trans::kYes, 64, 256, 17, 1.0f, 0.0f},
      {Trans::kYes, Trans::kNo, 256, 33, 64, 0.5f, 1.0f},  {Trans::kYes, Trans::kYes, 19, 45, 130, -1.0f, 0.25f},
      {Trans::kNo, Trans::kNo, 256, 256, 256, 1.0f, 0.0f},
  };
  // a fixed pseudo-random fill (no RNG stream needed: the data only has to be generic)
  uint32_t state = 12345;
  auto next = [&]() {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(static_cast<int32_t>(state >> 8) % 2001 - 1000) / 1000.0f;
  };
  for (const Case& c : cases) {
    const int ar = c.ta == Trans::kNo ? c.m : c.k, ac = c.ta == Trans::kNo ? c.k : c.m;
    const int br = c.tb == Trans::kNo ? c.k : c.n, bc = c.tb == Trans::kNo ? c.n : c.k;
    std::vector<float> a(static_cast<size_t>(ar) * ac), b(static_cast<size_t>(br) * bc),
        cm(static_cast<size_t>(c.m) * c.n);
    for (float& x : a) x = next();
    for (float& x : b) x = next();
    for (float& x : cm) x = next();
    std::vector<float> c0 = cm;
    fn(c.ta, c.tb, c.m, c.n, c.k, c.alpha, a.data(), ac, b.data(), bc, c.beta, cm.data(), c.n);
    double worst = 0;
    int wi = 0, wj = 0;
    double want_w = 0, got_w = 0;
    for (int i = 0; i < c.m; ++i) {
      for (int j = 0; j < c.n; ++j) {
        double sum = 0, scale = 0;
        for (int p = 0; p < c.k; ++p) {
          const double x = c.ta == Trans::kNo ? a[static_cast<size_t>(i) * ac + p] : a[static_cast<size_t>(p) * ac + i];
          const double y = c.tb == Trans::kNo ? b[static_cast<size_t>(p) * bc + j] : b[static_cast<size_t>(j) * bc + p];
          sum += x * y;
          scale += std::fabs(x * y);
        }
        const double want = c.alpha * sum + (c.beta != 0 ? c.beta * c0[static_cast<size_t>(i) * c.n + j] : 0.0);
        const double got = cm[static_cast<size_t>(i) * c.n + j];
        // relative to the size of the terms summed: cancellation does not make a correct result look wrong
        const double err = std::fabs(got - want) / (std::fabs(c.alpha) * scale + std::fabs(c.beta) + 1e-30);
        if (!(err <= worst)) {  // NaN counts as worst
          worst = std::isnan(err) ? INFINITY : err;
          wi = i;
          wj = j;
          want_w = want;
          got_w = got;
        }
      }
    }
    const double limit = tol + c.k * tol_per_term;
    if (!(worst <= limit)) {
      char line[360];
      std::snprintf(line, sizeof(line),
                    "%s %s%s %dx%dx%d gives C[%d][%d] = %.6g where the exact product is %.6g (relative error %.2g, "
                    "allowed %.2g)",
                    what, c.ta == Trans::kNo ? "N" : "T", c.tb == Trans::kNo ? "N" : "T", c.m, c.n, c.k, wi, wj, got_w,
                    want_w, worst, limit);
      return line;
    }
  }
  return "";
}

std::string selfCheck() {
  const std::string problem = checkSgemm(&gemm<float>);
  if (problem.empty()) return "";
  const char* forced = std::getenv("OPENBLAS_CORETYPE");
  return "OpenBLAS computes wrong results on this CPU (kernels " + std::string(coreName()) + "): " + problem +
         ". Refusing to train. Set OPENBLAS_CORETYPE to a kernel family this OpenBLAS build handles (e.g. "
         "OPENBLAS_CORETYPE=Haswell) in the environment before starting" +
         (forced ? std::string(" (it is now ") + forced + ")" : std::string(" (it is unset now)")) +
         ", or install a newer OpenBLAS";
}

void setThreads(int threads) { openblas_set_num_threads(threads < 1 ? 1 : threads); }
int threads() { return openblas_get_num_threads(); }
const char* coreName() { return openblas_get_corename(); }

}  // namespace cemsac::util::blas
