// Row-major GEMM/GEMV over CBLAS (OpenBLAS), templated on the scalar.
//
// The networks call these on their flat parameter buffers directly (no Eigen temporaries, no
// copies). float is the training type; double exists so that every backward pass can be checked
// against central finite differences with the very same code (sgemm vs dgemm is the only
// difference). <cblas.h> is included by blas.cpp only, so users of the core need no BLAS headers.
//
// Threads: the core never runs two thread pools against each other. Its own threads
// (util/thread_team.hpp) split a batch, and OpenBLAS is pinned to one thread while they run;
// setThreads() is process-wide (OpenBLAS has a single pool).
#pragma once

namespace cemsac::blas {

enum class Trans { kNo, kYes };

// C (m x n) = alpha * op(A) (m x k) * op(B) (k x n) + beta * C, all row-major with leading
// dimensions lda, ldb, ldc (of the stored, untransposed matrices). beta = 0 overwrites C
// (NaNs in C are not propagated, as BLAS specifies).
template <class S>
void gemm(Trans ta, Trans tb, int m, int n, int k, S alpha, const S* a, int lda, const S* b,
          int ldb, S beta, S* c, int ldc);

// y = alpha * op(A) * x + beta * y, A stored row-major as m x n with leading dimension lda.
// op(A) is m x n (Trans::kNo: y has m entries) or n x m (Trans::kYes: y has n entries).
template <class S>
void gemv(Trans ta, int m, int n, S alpha, const S* a, int lda, const S* x, S beta, S* y);

// OpenBLAS's own thread count (process-wide). The core's updates require 1 (see above).
void setThreads(int threads);
int threads();
// The kernel family OpenBLAS selected for this CPU (e.g. "Haswell", "SkylakeX"); it can be
// forced with the environment variable OPENBLAS_CORETYPE before the process starts.
const char* coreName();

}  // namespace cemsac::blas
