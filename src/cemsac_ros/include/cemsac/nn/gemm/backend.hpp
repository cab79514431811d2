// The GEMM backends' interface: which kernels the float networks run on, OpenBLAS
// (cblas_sgemm, nn/gemm/openblas.hpp) or oneDNN (Debian's libdnnl 2.6 matmul primitives,
// nn/gemm/onednn.hpp), in fp32 or bf16 (nn/gemm/bf16.hpp), and the per-layer kernel object a
// workspace owns (MlpKernels). One file per backend under this interface, each giving one
// GemmBackendRecord to the backend registry (below); a network workspace is handed its
// GemmConfig explicitly (nn/mlp.hpp), so two networks in one process may run on different
// backends. docs/extending.md, "A GEMM backend", adds one; test/nn/test_gemm_registry.cpp
// registers a test-only backend and trains on it.
//
// The interface is per network layer (MlpKernels): forward (x W^T + b, then the hidden
// activation), backward (dW = delta^T X and delta W). OpenBLAS runs each as one sgemm/sgemv
// (nn/gemm/openblas.hpp), exactly the calls the networks made before backends existed (so that
// path is bit-identical); it needs no kernel object, since it plans nothing: it is the networks'
// default path, double's only one, and every backend's fallback for an unplanned shape.
// oneDNN runs each as one matmul primitive created when the workspace is built (MlpWorkspace
// owns a plan): bias and activation fused into the forward matmul, user-managed scratchpads,
// one primitive per (layer, operation, row count), so an update creates no primitive.
//
// Row counts: oneDNN primitives have fixed shapes (2.6's fast brgemm kernels refuse runtime
// dimensions; runtime dims fall back to its reference kernel, measured 50x slower), so a plan
// holds primitives for the row ranges [r0, r1) the update actually uses: the whole workspace
// [0, max_rows) and the ThreadTeam::share() split of it into GemmConfig::threads blocks. Any
// other range (a short batch, one row when acting, a leading dimension other than the layer's
// width) runs on OpenBLAS fp32 for that call: always correct, deterministic (the path depends
// only on the shape).
//
// bf16: the matmul inputs (activations, weights, deltas) are rounded to bf16, products are
// accumulated and written in fp32. Parameters, gradients and Adam state stay fp32; each forward
// converts the layer's weights (into buffers sized at construction), so the master weights are
// never rounded. Width-1 layers (a critic's output) stay fp32 GEMV on OpenBLAS. double always
// runs on OpenBLAS (dgemm): the gradient checks are unchanged.
//
// Threads: every kernel is single-threaded; the core's ThreadTeam supplies the parallelism.
// Debian's oneDNN uses OpenMP, so each calling thread is pinned to one OpenMP thread before a
// primitive runs (no OpenMP team is ever started).
//
// Allocation: our code allocates nothing per call. oneDNN 2.6's primitive execute itself builds
// a small std::unordered_map of its arguments (6 to 8 blocks of a few dozen bytes, freed before
// it returns); that is inside the library and cannot be avoided through its public API. On AVX2
// (no brgemm matmul in 2.6) the f32 matmuls run gemm:jit, whose driver also generates its JIT
// code in the process's first calls (about 24,000 blocks over a small SAC's first 5 updates,
// once), then allocates as brgemm does (test_no_alloc prints both).
// inLibraryCall() is true on a thread while it is inside oneDNN (the allocation test uses it to
// tell the library's bookkeeping from ours, and counts both).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cemsac::nn {

// A backend is named by its registry name (GemmBackendRecord::name), the value of a run's
// `gemm_backend:`; "auto" is a rule that resolve() turns into one. The shipped names:
namespace gemm_backend {
inline constexpr const char* kAuto = "auto";
inline constexpr const char* kOpenBlas = "openblas";
inline constexpr const char* kOneDnn = "onednn";
}  // namespace gemm_backend

enum class Precision { kFp32, kBf16 };
const char* toString(Precision p);
// Parse "fp32" | "bf16"; throws std::invalid_argument.
Precision precisionFromString(const std::string& name);

struct GemmConfig {
  std::string backend = gemm_backend::kOpenBlas;  // a registered name, or "auto"
  Precision precision = Precision::kFp32;
  // The team size whose row split of a batch the plans hold primitives for (SacConfig::threads).
  int threads = 1;

  // The same backend and precision, planned for a team of `t` threads (an agent's own count).
  GemmConfig withThreads(int t) const {
    GemmConfig c = *this;
    c.threads = t;
    return c;
  }
};

// The backend `auto` chooses on this CPU (util/cpu.hpp's view of it, so under any ISA limit),
// and why, in one line: oneDNN where its ISA is an AVX-512 one, OpenBLAS otherwise (on AVX2
// oneDNN's gemm:jit path measured faster but a corrupted heap was seen on it; docs/training.md's
// backend table, docs/benchmarks.md the measurements). bf16 under auto is oneDNN.
const char* autoBackend();
std::string autoBackendReason();

// The backend actually used: auto resolves to autoBackend() (oneDNN for bf16). Throws
// std::invalid_argument for a name the registry does not hold (listing those it holds), for bf16
// with a backend that has no bf16 GEMM, for a precision this machine cannot run on the backend
// (its record's unavailable() text, e.g. bf16 without AVX-512) and for threads outside 1..8.
GemmConfig resolve(const GemmConfig& c);

// Start-up check of a backend and precision: OpenBLAS's util::blas::selfCheck() (OpenBLAS stays
// in use with every backend: GEMV, width-1 layers, unplanned shapes), then the backend's own
// (oneDNN: the same small cases through oneDNN matmul, fp32 within 1e-4 and bf16 within the
// bound stated in util::blas::checkSgemm's bf16 tolerance). "" when it computes correctly, else
// what went wrong and the fix. The trainer refuses to train otherwise. A configuration this
// machine cannot run at all (bf16 without AVX-512) returns resolve()'s text, which says so.
std::string gemmSelfCheck(const GemmConfig& c);

// --- the per-layer kernels a float workspace uses --------------------------------------------
// One object per MlpWorkspace (created from the network's layer sizes and activation); calls for
// disjoint row ranges may run concurrently. entry(r0, r1, ldx) returns a handle for a planned
// range, or -1: the caller then uses its OpenBLAS code (unplanned shape).
struct MlpShape {
  std::vector<int> sizes;  // in, hidden..., out
  int activation = 0;      // nn::Activation as int (0 relu, 1 tanh, 2 leaky relu)
  // The input-gradient columns [dx_first, dx_first + dx_count) the workspace's owner asks for
  // (a critic: its action columns); dx_count = 0: none declared.
  int dx_first = 0, dx_count = 0;
};

class MlpKernels {
 public:
  virtual ~MlpKernels() = default;
  virtual int entry(int r0, int r1, int ldx) const = 0;
  // Layer l (out > 1) on the rows of entry e: y (rows x out, contiguous) = act(x W^T + b),
  // activation for hidden layers only. x: the rows' input (leading dimension = layer width).
  // wbf (bf16 kernels; nullptr: round w here): w already rounded to bf16 by its owner, valid
  // until the backward of this forward has run.
  virtual void forwardLayer(int e, int l, const float* x, const float* w, const float* b, float* y,
                            const uint16_t* wbf) = 0;
  // Layer l (out > 1) after forwardLayer of the same entry and rows: gw = delta^T X (if gw),
  // next = delta W (rows x in, if next). delta: rows x out, contiguous.
  virtual void backwardLayer(int e, int l, const float* delta, const float* x, const float* w, float* gw,
                             float* next) = 0;
  // Layer 0 (out > 1) of a shape that declares input-gradient columns: gw as backwardLayer's,
  // and dxc (rows x dx_count, contiguous) = columns [dx_first, dx_first + dx_count) of delta W,
  // without the product for the other columns (a Humanoid-v3 critic: 17 of its 393 inputs).
  virtual void backwardInputColumns(int e, const float* delta, const float* x, const float* w, float* gw,
                                    float* dxc) = 0;
  // A copy for another workspace (its own buffers; shares nothing mutable).
  virtual std::unique_ptr<MlpKernels> clone() const = 0;
  // True when the matmuls take bf16 inputs.
  virtual bool bf16() const = 0;
  virtual std::string describe() const = 0;
};

// The kernels of a resolved config: its backend's make() (oneDNN: makeOneDnnKernels), nullptr
// for OpenBLAS (the networks call nn/gemm/openblas.hpp themselves).
std::unique_ptr<MlpKernels> makeMlpKernels(const MlpShape& shape, int max_rows, const GemmConfig& resolved);

// --- the backend registry --------------------------------------------------------------------
// One backend: the name it is asked for by, what it checks, and the factory of its kernels. The
// shipped ones come from their own files (openBlasBackend() in openblas.cpp, oneDnnBackend() in
// onednn.cpp), listed once in builtinGemmBackends() (backend.cpp).
struct GemmBackendRecord {
  std::string name;   // gemm_backend's value: lower case letters, digits and '_', not "auto"
  bool bf16 = false;  // it runs precision bf16 (resolve() refuses bf16 with any other backend)
  // "" when this machine can run the backend in precision p, else why not and the fix (resolve()
  // throws it). Empty function: always available.
  std::function<std::string(Precision p)> unavailable;
  // Its own start-up check of a resolved config, after OpenBLAS's (gemmSelfCheck): "" or what
  // is wrong and the fix. Empty function: nothing beyond OpenBLAS's check.
  std::function<std::string(const GemmConfig& resolved)> self_check;
  // The kernels of one workspace (MlpKernels above). Empty function, or nullptr returned: that
  // workspace runs the networks' own OpenBLAS calls.
  std::function<std::unique_ptr<MlpKernels>(const MlpShape& shape, int max_rows, const GemmConfig& resolved)> make;
};

// Adds a backend after the shipped ones. Throws std::invalid_argument for a taken or malformed
// name. Register once, from one thread, before building any configuration that names it: like
// the algorithm registry, nothing reads it on a hot path, so it takes no lock.
void registerGemmBackend(GemmBackendRecord record);
// The record of a registered name; throws std::invalid_argument naming the registered ones.
const GemmBackendRecord& findGemmBackend(const std::string& name);
// "auto", then every registered name in order: the values of gemm_backend (the reference stays
// valid; registration appends to it).
const std::vector<std::string>& gemmBackendNames();

}  // namespace cemsac::nn
