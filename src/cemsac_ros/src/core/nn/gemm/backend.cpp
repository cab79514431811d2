#include "cemsac/nn/gemm/backend.hpp"

#include "cemsac/nn/gemm/onednn.hpp"
#include "cemsac/nn/gemm/openblas.hpp"

#include <stdexcept>
#include <utility>
#include <vector>

#include "cemsac/util/blas.hpp"
#include "cemsac/util/cpu.hpp"

namespace cemsac::nn {

const char* toString(Precision p) {
  switch (p) {
    case Precision::kFp32:
      return "fp32";
    case Precision::kBf16:
      return "bf16";
  }
  return "?";
}

Precision precisionFromString(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  throw std::invalid_argument("precision = '" + name + "' is unknown; use fp32 or bf16");
}

namespace {
// The shipped backends, in the order gemm_backend lists them. A new backend: its file, and one
// line here.
std::vector<GemmBackendRecord> builtinGemmBackends() {
  return {
      openBlasBackend(),
      oneDnnBackend(),
  };
}

struct Registry {
  std::vector<GemmBackendRecord> backends;
  std::vector<std::string> names;  // "auto", then the backends' names
};

Registry& registry() {
  static Registry r = [] {
    Registry reg;
    reg.names.push_back(gemm_backend::kAuto);
    for (GemmBackendRecord& b : builtinGemmBackends()) {
      reg.names.push_back(b.name);
      reg.backends.push_back(std::move(b));
    }
    return reg;
  }();
  return r;
}

std::string joinNames(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}
}  // namespace

void registerGemmBackend(GemmBackendRecord record) {
  const std::string& n = record.name;
  const bool well_formed =
      !n.empty() && n.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
  if (!well_formed || n == gemm_backend::kAuto) {
    throw std::invalid_argument("registerGemmBackend: name '" + n +
                                "' is invalid; use lower case letters, digits and '_', and not 'auto'");
  }
  Registry& r = registry();
  for (const GemmBackendRecord& b : r.backends) {
    if (b.name == n) throw std::invalid_argument("registerGemmBackend: backend '" + n + "' is already registered");
  }
  r.names.push_back(n);
  r.backends.push_back(std::move(record));
}

const GemmBackendRecord& findGemmBackend(const std::string& name) {
  for (const GemmBackendRecord& b : registry().backends) {
    if (b.name == name) return b;
  }
  throw std::invalid_argument("gemm_backend = '" + name + "' is unknown; use " + joinNames(registry().names));
}

const std::vector<std::string>& gemmBackendNames() { return registry().names; }

// oneDNN on its AVX-512 ISAs (brgemm kernels, about twice OpenBLAS's rate). On AVX2 oneDNN 2.6
// runs gemm:jit, measured about 10 % faster than OpenBLAS there, but trainers on it interrupted
// by SIGINT died of a corrupted heap in 5 of 34 runs (0 of 18 on OpenBLAS; docs/learning_core.md
// "GEMM backends"), so auto keeps OpenBLAS there until that is understood.
const char* autoBackend() { return util::cpu().onednn_avx512 ? gemm_backend::kOneDnn : gemm_backend::kOpenBlas; }

std::string autoBackendReason() {
  const util::CpuFeatures& f = util::cpu();
  const std::string chosen = autoBackend();
  return "gemm_backend auto = " + chosen + " on oneDNN ISA " + f.onednn_isa + " (" + util::cpuLabel() + ")" +
         (f.onednn_avx512 ? "" : ": oneDNN only on its AVX-512 ISAs (gemm_backend: onednn forces it)");
}

GemmConfig resolve(const GemmConfig& c) {
  if (c.threads < 1 || c.threads > 8) {
    throw std::invalid_argument("GemmConfig.threads = " + std::to_string(c.threads) + " is invalid; use 1 to 8");
  }
  GemmConfig r = c;
  const bool bf16 = c.precision == Precision::kBf16;
  if (c.backend == gemm_backend::kAuto) r.backend = bf16 ? gemm_backend::kOneDnn : autoBackend();
  const GemmBackendRecord& b = findGemmBackend(r.backend);
  if (bf16 && !b.bf16) {
    std::string with;
    for (const GemmBackendRecord& o : registry().backends) {
      if (o.bf16) with += o.name + " or ";
    }
    throw std::invalid_argument("precision = bf16 needs gemm_backend = " + with + "auto (" + b.name +
                                " has no bf16 GEMM here); use precision = fp32 with " + b.name);
  }
  if (b.unavailable) {
    const std::string why = b.unavailable(c.precision);
    if (!why.empty()) throw std::invalid_argument(why);
  }
  return r;
}

std::string gemmSelfCheck(const GemmConfig& c) {
  GemmConfig r;
  try {
    r = resolve(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  // OpenBLAS stays in use with every backend (GEMV, width-1 layers, unplanned shapes)
  const std::string blas_problem = util::blas::selfCheck();
  if (!blas_problem.empty()) return blas_problem;
  const GemmBackendRecord& b = findGemmBackend(r.backend);
  return b.self_check ? b.self_check(r) : std::string();
}

std::unique_ptr<MlpKernels> makeMlpKernels(const MlpShape& shape, int max_rows, const GemmConfig& resolved) {
  if (resolved.backend == gemm_backend::kAuto) return nullptr;  // not resolved: the default path
  const GemmBackendRecord& b = findGemmBackend(resolved.backend);
  return b.make ? b.make(shape, max_rows, resolved) : nullptr;
}

}  // namespace cemsac::nn
