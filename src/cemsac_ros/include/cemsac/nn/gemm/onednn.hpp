// The oneDNN backend (Debian's libdnnl 2.6): matmul primitives per layer and row range, built
// when a workspace is built (nn/gemm/backend.hpp describes the plan, the bf16 path, threads and
// allocation), and the oneDNN utilities the checks and benchmarks use.
#pragma once

#include <memory>
#include <string>

#include "cemsac/nn/gemm/backend.hpp"

namespace cemsac::nn {

// The kernels of a resolved oneDNN config (backend kOneDnn) for a network of this shape.
std::unique_ptr<MlpKernels> makeOneDnnKernels(const MlpShape& shape, int max_rows, const GemmConfig& resolved);

// The registry's record of oneDNN (fp32 and bf16; nn/gemm/backend.hpp).
GemmBackendRecord oneDnnBackend();

// Why this machine cannot run bf16 matmuls, or "" where it can. oneDNN 2.6 has bf16 matmul
// kernels only for its AVX-512 ISAs (avx512_core emulates the bf16 dot products, AVX512_BF16
// runs them natively); on an AVX2-only CPU, or under ONEDNN_MAX_CPU_ISA=AVX2, it has none. The
// text names the CPU's flags, oneDNN's ISA and any limit, and the fix (precision: fp32).
// Where oneDNN's ISA is an AVX-512 one, a small bf16 primitive is built once to be sure.
const std::string& bf16Unavailable();

// A GEMM with util::blas::gemm<float>'s signature, computed by one oneDNN matmul created for the call
// (for the check and the benchmark's peak, not for the networks). bf16 = true rounds A and B to
// bf16 first (into temporaries).
void oneDnnSgemm(bool bf16, bool ta, bool tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
                 int ldb, float beta, float* c, int ldc);

// GFLOP/s of one n x n x n oneDNN matmul (fp32 or bf16 inputs, fp32 out) on this thread, the
// primitive created once and run `reps` times after a warm-up (bench_update's yardstick).
double oneDnnPeakGflops(bool bf16, int n, int reps);

// True on a thread while it executes a oneDNN primitive (see "Allocation" above).
bool inLibraryCall();

}  // namespace cemsac::nn
