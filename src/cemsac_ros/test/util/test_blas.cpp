// util/blas.hpp: the row-major wrappers against naive loops, in float and double.
#include "cemsac/util/blas.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <cemsac_common/rng.hpp>
#include <string>
#include <vector>

namespace cemsac::util::blas {
namespace {

template <class S>
void fill(std::vector<S>& v, Rng& rng) {
  for (auto& x : v) x = static_cast<S>(rng.uniform(-1, 1));
}

template <class S>
void checkGemm(Trans ta, Trans tb, double tol) {
  Rng rng(7);
  const int m = 5, n = 4, k = 3;
  // stored shapes with padding in the leading dimensions
  const int ar = ta == Trans::kNo ? m : k, ac = ta == Trans::kNo ? k : m;
  const int br = tb == Trans::kNo ? k : n, bc = tb == Trans::kNo ? n : k;
  const int lda = ac + 2, ldb = bc + 1, ldc = n + 3;
  std::vector<S> a(ar * lda), b(br * ldb), c(m * ldc), c0;
  fill(a, rng);
  fill(b, rng);
  fill(c, rng);
  c0 = c;
  gemm<S>(ta, tb, m, n, k, S(2), a.data(), lda, b.data(), ldb, S(0.5), c.data(), ldc);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      double s = 0;
      for (int p = 0; p < k; ++p) {
        const double av = ta == Trans::kNo ? a[i * lda + p] : a[p * lda + i];
        const double bv = tb == Trans::kNo ? b[p * ldb + j] : b[j * ldb + p];
        s += av * bv;
      }
      EXPECT_NEAR(c[i * ldc + j], 2 * s + 0.5 * c0[i * ldc + j], tol) << i << "," << j;
    }
  }
}

TEST(Blas, GemmAllTransposesFloatAndDouble) {
  for (Trans ta : {Trans::kNo, Trans::kYes}) {
    for (Trans tb : {Trans::kNo, Trans::kYes}) {
      checkGemm<float>(ta, tb, 1e-5);
      checkGemm<double>(ta, tb, 1e-13);
    }
  }
}

TEST(Blas, GemvBothDirections) {
  Rng rng(3);
  const int m = 4, n = 3, lda = 5;
  std::vector<double> a(m * lda), x(m), y(m), yt(n);
  fill(a, rng);
  fill(x, rng);
  // y = A x (x has n entries)
  gemv<double>(Trans::kNo, m, n, 1.0, a.data(), lda, x.data(), 0.0, y.data());
  for (int i = 0; i < m; ++i) {
    double s = 0;
    for (int j = 0; j < n; ++j) s += a[i * lda + j] * x[j];
    EXPECT_NEAR(y[i], s, 1e-14);
  }
  // yt = A^T x (x has m entries)
  gemv<double>(Trans::kYes, m, n, 1.0, a.data(), lda, x.data(), 0.0, yt.data());
  for (int j = 0; j < n; ++j) {
    double s = 0;
    for (int i = 0; i < m; ++i) s += a[i * lda + j] * x[i];
    EXPECT_NEAR(yt[j], s, 1e-14);
  }
}

// The start-up check (the trainer refuses to train when it fails): OpenBLAS passes; a GEMM
// that is wrong in one element of one case, or returns NaN, is caught and described.
void sgemmOffByOne(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
                   int ldb, float beta, float* c, int ldc) {
  gemm<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
  if (m == 256 && n == 256) c[5 * ldc + 7] += 0.05f;  // an error of about 1e-3 of the terms' size
}
void sgemmNaN(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b, int ldb,
              float beta, float* c, int ldc) {
  gemm<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
  if (ta == Trans::kYes && tb == Trans::kYes) c[0] = NAN;
}

TEST(Blas, SelfCheckPassesOpenBlasAndCatchesWrongResults) {
  EXPECT_EQ(checkSgemm(&gemm<float>), "");
  EXPECT_EQ(selfCheck(), "");
  const std::string off = checkSgemm(&sgemmOffByOne);
  EXPECT_NE(off.find("256x256x256"), std::string::npos) << off;
  EXPECT_NE(off.find("C[5][7]"), std::string::npos) << off;
  const std::string nan = checkSgemm(&sgemmNaN);
  EXPECT_NE(nan.find("TT"), std::string::npos) << nan;
}

TEST(Blas, ThreadCountAndCoreName) {
  // single-threaded from the library's load on, before any network is built and whatever the
  // core count (OpenBLAS alone would start one thread per core)
  EXPECT_EQ(threads(), 1);
  setThreads(2);
  EXPECT_EQ(threads(), 2);
  setThreads(1);
  EXPECT_EQ(threads(), 1);
  ASSERT_NE(coreName(), nullptr);
  EXPECT_FALSE(std::string(coreName()).empty());
}

}  // namespace
}  // namespace cemsac::util::blas
