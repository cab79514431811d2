// Row-major GEMM/GEMV over CBLAS (OpenBLAS), templated on the scalar.
//
// The networks call these on their flat parameter buffers directly (no Eigen temporaries, no
// copies). float is the training type; double exists so that every backward pass can be checked
// against central finite differences with the very same code (sgemm vs dgemm is the only
// difference). <cblas.h> is included by blas.cpp only, so users of the core need no BLAS headers.
//
// Threads: the core never runs two thread pools against each other. Its own threads
// (util/thread_team.hpp) split a batch, and OpenBLAS runs on one thread in any process that links
// the core (set once when the library loads, blas.cpp); setThreads() is process-wide (OpenBLAS
// has a single pool) and is for benchmarks of OpenBLAS itself, which set it back to 1.
#pragma once

#include <string>

namespace cemsac::util::blas {

enum class Trans { kNo, kYes };

// C (m x n) = alpha * op(A) (m x k) * op(B) (k x n) + beta * C, all row-major with leading
// dimensions lda, ldb, ldc (of the stored, untransposed matrices). beta = 0 overwrites C
// (NaNs in C are not propagated, as BLAS specifies).
template <class S>
void gemm(Trans ta, Trans tb, int m, int n, int k, S alpha, const S* a, int lda, const S* b, int ldb, S beta, S* c,
          int ldc);

// y = alpha * op(A) * x + beta * y, A stored row-major as m x n with leading dimension lda.
// op(A) is m x n (Trans::kNo: y has m entries) or n x m (Trans::kYes: y has n entries).
template <class S>
void gemv(Trans ta, int m, int n, S alpha, const S* a, int lda, const S* x, S beta, S* y);

// --- start-up check of the arithmetic ---------------------------------------------------------
// Some OpenBLAS builds compute wrong results on some recent CPUs unless OPENBLAS_CORETYPE names
// a kernel family they handle. Training on such a BLAS gives a run that looks fine and is not,
// so the trainer checks first.

// A float GEMM with the signature of gemm<float> (for checking another implementation).
using SgemmFn = void (*)(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
                         int ldb, float beta, float* c, int ldc);

// Compares fn with a naive double-precision product on small cases of every transpose
// combination, shapes that exercise the kernels' edge handling (odd sizes, a 256-wide layer),
// and alpha/beta != 1/0. The error of an element is measured relative to the size of the terms
// summed (|alpha| sum_p |a_ip b_pj| + |beta|). Returns "" when every element is within
// tol + k * tol_per_term for a reduction of length k, else what differed, and by how much.
// fp32 (the defaults): 1e-4 (float's rounding over these reductions is below 1e-5).
// bf16 inputs (kBf16Tolerance): rounding a and b to bf16 (8 significant bits) costs at most
// 2^-8 relative each, so a product is off by at most 2^-7 + 2^-16; summing k products in fp32
// adds at most k * 2^-24 (plus alpha and beta's two roundings): tol = 2^-7 + 2^-16 + 2 * 2^-24,
// tol_per_term = 2^-24.
inline constexpr double kBf16Tolerance = 1.0 / 128 + 1.0 / 65536 + 2.0 / 16777216;
inline constexpr double kBf16TolerancePerTerm = 1.0 / 16777216;
std::string checkSgemm(SgemmFn fn, double tol = 1e-4, double tol_per_term = 0, const char* what = "sgemm");
// checkSgemm(gemm<float>), with the fix in the message: "" when OpenBLAS computes correctly.
std::string selfCheck();

// OpenBLAS's own thread count (process-wide; 1 from the library's load on). The core's updates
// require 1 (see above).
void setThreads(int threads);
int threads();
// The kernel family OpenBLAS selected for this CPU (e.g. "Haswell", "SkylakeX"); it can be
// forced with the environment variable OPENBLAS_CORETYPE before the process starts.
const char* coreName();

}  // namespace cemsac::util::blas
