#include "cemsac/nn/gemm_backend.hpp"

#include <fstream>
#include <stdexcept>

#include "cemsac/util/blas.hpp"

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

const char* toString(Precision p) { return p == Precision::kBf16 ? "bf16" : "fp32"; }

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

int cpuFamily() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("cpu family", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon == std::string::npos) return -1;
      try {
        return std::stoi(line.substr(colon + 1));
      } catch (const std::exception&) {
        return -1;
      }
    }
  }
  return -1;
}

namespace detail {
// oneDNN's view of the CPU (gemm_onednn.cpp): true when its AVX-512 kernels are dispatched
bool oneDnnHasAvx512Core();
}  // namespace detail

namespace {
GemmConfig& current() {
  static GemmConfig c;
  return c;
}
}  // namespace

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
    r.backend = GemmBackend::kOneDnn;
  } else if (c.backend == GemmBackend::kAuto) {
    r.backend = detail::oneDnnHasAvx512Core() ? GemmBackend::kOneDnn : GemmBackend::kOpenBlas;
  }
  return r;
}

const GemmConfig& currentGemm() { return current(); }

ScopedGemm::ScopedGemm(const GemmConfig& c) : previous_(current()) { current() = resolve(c); }
ScopedGemm::~ScopedGemm() { current() = previous_; }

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
    problem = e.what();
  }
  if (problem.empty()) return "";
  return "oneDNN (ISA " + oneDnnIsa() + ") computes wrong results in " + toString(r.precision) + ": " + problem +
         ". Refusing to train. Use gemm_backend = openblas and precision = fp32";
}

}  // namespace cemsac::nn
