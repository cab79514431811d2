#include "cemsac/nn/gemm/backend.hpp"

#include "cemsac/nn/gemm/onednn.hpp"

#include <stdexcept>

#include "cemsac/util/blas.hpp"
#include "cemsac/util/cpu.hpp"

namespace cemsac::nn {

const char* toString(GemmBackend b) {
  switch (b) {
    case GemmBackend::kAuto:
      return "auto";
    case GemmBackend::kOpenBlas:
      return "openblas";
    case GemmBackend::kOneDnn:
      return "onednn";
  }
  return "?";
}

const char* toString(Precision p) {
  switch (p) {
    case Precision::kFp32:
      return "fp32";
    case Precision::kBf16:
      return "bf16";
  }
  return "?";
}

GemmBackend gemmBackendFromString(const std::string& name) {
  if (name == "auto") return GemmBackend::kAuto;
  if (name == "openblas") return GemmBackend::kOpenBlas;
  if (name == "onednn") return GemmBackend::kOneDnn;
  throw std::invalid_argument("gemm_backend = '" + name + "' is unknown; use auto, openblas or onednn");
}

Precision precisionFromString(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  throw std::invalid_argument("precision = '" + name + "' is unknown; use fp32 or bf16");
}

// oneDNN on its AVX-512 ISAs (brgemm kernels, about twice OpenBLAS's rate). On AVX2 oneDNN 2.6
// runs gemm:jit, measured about 10 % faster than OpenBLAS there, but trainers on it interrupted
// by SIGINT died of a corrupted heap in 5 of 34 runs (0 of 18 on OpenBLAS; docs/learning_core.md
// "GEMM backends"), so auto keeps OpenBLAS there until that is understood.
GemmBackend autoBackend() { return util::cpu().onednn_avx512 ? GemmBackend::kOneDnn : GemmBackend::kOpenBlas; }

std::string autoBackendReason() {
  const util::CpuFeatures& f = util::cpu();
  const std::string chosen = toString(autoBackend());
  return "gemm_backend auto = " + chosen + " on oneDNN ISA " + f.onednn_isa + " (" + util::cpuLabel() + ")" +
         (f.onednn_avx512 ? "" : ": oneDNN only on its AVX-512 ISAs (gemm_backend: onednn forces it)");
}

GemmConfig resolve(const GemmConfig& c) {
  if (c.threads < 1 || c.threads > 8) {
    throw std::invalid_argument("GemmConfig.threads = " + std::to_string(c.threads) + " is invalid; use 1 to 8");
  }
  GemmConfig r = c;
  if (c.precision == Precision::kBf16) {
    if (c.backend == GemmBackend::kOpenBlas) {
      throw std::invalid_argument(
          "precision = bf16 needs gemm_backend = onednn or auto (OpenBLAS has no bf16 GEMM here); use precision = "
          "fp32 with openblas");
    }
    if (!bf16Unavailable().empty()) throw std::invalid_argument(bf16Unavailable());
    r.backend = GemmBackend::kOneDnn;
  } else if (c.backend == GemmBackend::kAuto) {
    r.backend = autoBackend();
  }
  return r;
}

namespace {
void checkF32(blas::Trans ta, blas::Trans tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
              int ldb, float beta, float* c, int ldc) {
  oneDnnSgemm(false, ta == blas::Trans::kYes, tb == blas::Trans::kYes, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void checkBf16(blas::Trans ta, blas::Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
               const float* b, int ldb, float beta, float* c, int ldc) {
  oneDnnSgemm(true, ta == blas::Trans::kYes, tb == blas::Trans::kYes, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
}  // namespace

std::string gemmSelfCheck(const GemmConfig& c) {
  GemmConfig r;
  try {
    r = resolve(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  // OpenBLAS stays in use with every backend (GEMV, width-1 layers, unplanned shapes)
  const std::string blas_problem = blas::selfCheck();
  if (!blas_problem.empty()) return blas_problem;
  if (r.backend != GemmBackend::kOneDnn) return "";
  std::string problem;
  try {
    problem = r.precision == Precision::kBf16 ? blas::checkSgemm(&checkBf16, blas::kBf16Tolerance,
                                                                 blas::kBf16TolerancePerTerm, "oneDNN bf16 matmul")
                                              : blas::checkSgemm(&checkF32, 1e-4, 0, "oneDNN f32 matmul");
  } catch (const std::exception& e) {
    // it did not compute at all (oneDNN refused a primitive): its message names shape, ISA, cause
    return std::string(e.what()) + ". Refusing to train. Use gemm_backend = openblas and precision = fp32";
  }
  if (problem.empty()) return "";
  return "oneDNN (ISA " + util::cpu().onednn_isa + ") computes wrong results in " + toString(r.precision) + ": " +
         problem + ". Refusing to train. Use gemm_backend = openblas and precision = fp32";
}

std::unique_ptr<MlpKernels> makeMlpKernels(const MlpShape& shape, int max_rows, const GemmConfig& resolved) {
  switch (resolved.backend) {
    case GemmBackend::kOneDnn:
      return makeOneDnnKernels(shape, max_rows, resolved);
    case GemmBackend::kOpenBlas:  // the networks' own calls (nn/gemm/openblas.hpp)
    case GemmBackend::kAuto:      // not resolved: the default path
      return nullptr;
  }
  return nullptr;
}

}  // namespace cemsac::nn
