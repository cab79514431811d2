#include "cemsac/util/blas.hpp"

#include <cblas.h>

// OpenBLAS extensions; declared here so that the build does not depend on which cblas.h the
// Debian alternatives system points at (netlib's lacks them). Linking needs libopenblas.
extern "C" {
void openblas_set_num_threads(int num_threads);
int openblas_get_num_threads(void);
char* openblas_get_corename(void);
}

namespace cemsac::blas {
namespace {
CBLAS_TRANSPOSE cblasTrans(Trans t) { return t == Trans::kNo ? CblasNoTrans : CblasTrans; }
}  // namespace

template <>
void gemm<float>(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
                 const float* b, int ldb, float beta, float* c, int ldc) {
  cblas_sgemm(CblasRowMajor, cblasTrans(ta), cblasTrans(tb), m, n, k, alpha, a, lda, b, ldb, beta,
              c, ldc);
}

template <>
void gemm<double>(Trans ta, Trans tb, int m, int n, int k, double alpha, const double* a, int lda,
                  const double* b, int ldb, double beta, double* c, int ldc) {
  cblas_dgemm(CblasRowMajor, cblasTrans(ta), cblasTrans(tb), m, n, k, alpha, a, lda, b, ldb, beta,
              c, ldc);
}

template <>
void gemv<float>(Trans ta, int m, int n, float alpha, const float* a, int lda, const float* x,
                 float beta, float* y) {
  cblas_sgemv(CblasRowMajor, cblasTrans(ta), m, n, alpha, a, lda, x, 1, beta, y, 1);
}

template <>
void gemv<double>(Trans ta, int m, int n, double alpha, const double* a, int lda, const double* x,
                  double beta, double* y) {
  cblas_dgemv(CblasRowMajor, cblasTrans(ta), m, n, alpha, a, lda, x, 1, beta, y, 1);
}

void setThreads(int threads) { openblas_set_num_threads(threads < 1 ? 1 : threads); }
int threads() { return openblas_get_num_threads(); }
const char* coreName() { return openblas_get_corename(); }

}  // namespace cemsac::blas
