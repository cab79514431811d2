// The oneDNN backend (nn/gemm/onednn.hpp): matmul primitives per layer and row range, created
// once, executed through the C API with argument arrays built at construction.
#include <oneapi/dnnl/dnnl.h>
#include <oneapi/dnnl/dnnl.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "cemsac/nn/gemm/onednn.hpp"

#include "cemsac/nn/gemm/bf16.hpp"
#include "cemsac/util/blas.hpp"
#include "cemsac/util/cpu.hpp"
#include "cemsac/util/thread_team.hpp"

// libgomp (Debian's oneDNN runs on OpenMP); declared here so no -fopenmp is needed to compile.
extern "C" {
int omp_get_max_threads(void);
void omp_set_num_threads(int n);
}

namespace cemsac::nn {

namespace {

using dnnl::memory;
using dt = memory::data_type;
using tag = memory::format_tag;

thread_local bool t_in_library = false;

dnnl::engine& cpuEngine() {
  static dnnl::engine eng(dnnl::engine::kind::cpu, 0);
  return eng;
}

// One OpenMP thread for the calling thread (its own ICV; the first call on a thread may let
// libgomp allocate its per-thread state, inside the library call), then the primitive.
void execute(dnnl_primitive_t p, dnnl_stream_t s, int nargs, const dnnl_exec_arg_t* args) {
  t_in_library = true;
  if (omp_get_max_threads() != 1) omp_set_num_threads(1);
  const dnnl_status_t st = dnnl_primitive_execute(p, s, nargs, args);
  t_in_library = false;
  if (st != dnnl_success)
    throw std::runtime_error("oneDNN: primitive execution failed (status " + std::to_string(st) + ")");
}

// A primitive with its memory objects (handles set per call) and its C argument array.
struct Op {
  dnnl::primitive prim;
  std::vector<memory> mems;  // src, weights, [bias], dst, scratchpad
  std::vector<dnnl_exec_arg_t> args;
  std::string impl;
  bool has_bias = false;
  void run(dnnl_stream_t s, const void* src, const void* wei, const float* bias, float* dst) {
    mems[0].set_data_handle(const_cast<void*>(src));
    mems[1].set_data_handle(const_cast<void*>(wei));
    size_t i = 2;
    if (has_bias) mems[i++].set_data_handle(const_cast<float*>(bias));
    mems[i].set_data_handle(dst);
    execute(prim.get(), s, static_cast<int>(args.size()), args.data());
  }
};

// What a oneDNN status means for the user (dnnl::error's own text is one generic sentence).
std::string statusCause(dnnl_status_t st) {
  switch (st) {
    case dnnl_unimplemented:
      return "oneDNN has no kernel for this data type and shape on this ISA";
    case dnnl_out_of_memory:
      return "out of memory";
    case dnnl_invalid_arguments:
      return "invalid arguments";
    default:
      return "status " + std::to_string(static_cast<int>(st));
  }
}

// A oneDNN error where a primitive is built, as a message naming the shape, the ISA and the
// cause (`what` says which matmul: "layer 0 forward, rows [0, 256)").
[[noreturn]] void buildFailed(const dnnl::error& e, dt d, memory::dim m, memory::dim n, memory::dim k,
                              const std::string& what) {
  throw std::runtime_error(std::string("oneDNN could not build a ") + (d == dt::bf16 ? "bf16" : "f32") + " matmul (" +
                           std::to_string(m) + " x " + std::to_string(k) + ") * (" + std::to_string(k) + " x " +
                           std::to_string(n) + ")" + (what.empty() ? "" : ", " + what) + ", on oneDNN ISA " +
                           util::cpu().onednn_isa + " (" + util::cpuLabel() + "): " + statusCause(e.status) + " (" +
                           e.what() + ")");
}

// dst (m x n, row-major f32) = src (m x k, strides sa) * wei (k x n, strides sb) [+ bias] [act]
Op makeOp(dt d, memory::dim m, memory::dim n, memory::dim k, const memory::dims& sa, const memory::dims& sb, bool bias,
          int activation, bool fuse_activation, size_t* scratch, const std::string& what = "") try {
  dnnl::engine& eng = cpuEngine();
  const memory::desc a({m, k}, d, sa), b({k, n}, d, sb), c({m, n}, dt::f32, memory::dims{n, 1});
  const memory::desc bmd({1, n}, dt::f32, tag::ab);
  dnnl::primitive_attr attr;
  attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
  if (fuse_activation) {
    dnnl::post_ops po;
    // relu: max(z, 0); leaky: z > 0 ? z : slope z (NaN-preserving, as the networks' own loops)
    if (activation == 1) {
      po.append_eltwise(1.0f, dnnl::algorithm::eltwise_tanh, 0.0f, 0.0f);
    } else {
      po.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, activation == 2 ? 0.01f : 0.0f, 0.0f);
    }
    attr.set_post_ops(po);
  }
  const dnnl::matmul::desc md = bias ? dnnl::matmul::desc(a, b, bmd, c) : dnnl::matmul::desc(a, b, c);
  const dnnl::matmul::primitive_desc pd(md, attr, eng);
  Op op;
  op.prim = dnnl::matmul(pd);
  op.impl = pd.impl_info_str();
  op.has_bias = bias;
  op.mems.emplace_back(a, eng, nullptr);
  op.mems.emplace_back(b, eng, nullptr);
  if (bias) op.mems.emplace_back(bmd, eng, nullptr);
  op.mems.emplace_back(c, eng, nullptr);
  op.args = {{DNNL_ARG_SRC, op.mems[0].get()}, {DNNL_ARG_WEIGHTS, op.mems[1].get()}};
  if (bias) op.args.push_back({DNNL_ARG_BIAS, op.mems[2].get()});
  op.args.push_back({DNNL_ARG_DST, op.mems.back().get()});
  *scratch = std::max(*scratch, pd.scratchpad_desc().get_size());
  // the scratchpad memory is attached by the owner (one buffer per row range)
  op.mems.emplace_back(pd.scratchpad_desc(), eng, nullptr);
  op.args.push_back({DNNL_ARG_SCRATCHPAD, op.mems.back().get()});
  return op;
} catch (const dnnl::error& e) {
  buildFailed(e, d, m, n, k, what);
}

class OneDnnKernels final : public MlpKernels {
 public:
  OneDnnKernels(const MlpShape& shape, int max_rows, const GemmConfig& cfg)
      : shape_(shape), max_rows_(max_rows), cfg_(cfg), bf16_(cfg.precision == Precision::kBf16) {
    const int L = static_cast<int>(shape_.sizes.size()) - 1;
    size_t wtotal = 0;
    int maxw = 0;
    for (int l = 0; l < L; ++l) {
      w_off_.push_back(wtotal);
      wtotal += static_cast<size_t>(shape_.sizes[l]) * shape_.sizes[l + 1];
      maxw = std::max(maxw, shape_.sizes[l + 1]);
      if (bf16_) xbf_.emplace_back(static_cast<size_t>(max_rows) * shape_.sizes[l], uint16_t(0));
    }
    // the row ranges the update uses: the whole workspace and the team's split of it
    std::vector<std::pair<int, int>> ranges{{0, max_rows}};
    for (int s = 0; s < cfg.threads; ++s) {
      int64_t r0, r1;
      util::ThreadTeam::share(max_rows, s, cfg.threads, &r0, &r1);
      ranges.emplace_back(static_cast<int>(r0), static_cast<int>(r1));
    }
    const dt d = bf16_ ? dt::bf16 : dt::f32;
    for (const auto& [r0, r1] : ranges) {
      if (r1 - r0 < 2) continue;  // one row runs as GEMV
      bool seen = false;
      for (const Entry& e : entries_) seen = seen || (e.r0 == r0 && e.r1 == r1);
      if (seen) continue;
      Entry e;
      e.r0 = r0;
      e.r1 = r1;
      const memory::dim rows = r1 - r0;
      size_t scratch = 0;
      for (int l = 0; l < L; ++l) {
        const memory::dim in = shape_.sizes[l], out = shape_.sizes[l + 1];
        Layer ly;
        if (out > 1) {
          const std::string at = "layer " + std::to_string(l) + " of a " + std::to_string(in) +
                                 "-input network, rows [" + std::to_string(r0) + ", " + std::to_string(r1) + ")";
          // forward: X (rows x in) W^T (W stored out x in) + b, activation on hidden layers
          ly.fwd = makeOp(d, rows, out, in, {in, 1}, {1, in}, true, shape_.activation, l + 1 < L, &scratch,
                          at + ", forward");
          // weight gradient: delta^T (delta stored rows x out) X
          ly.dw = makeOp(d, out, in, rows, {1, out}, {in, 1}, false, 0, false, &scratch, at + ", weight gradient");
          // delta W
          ly.dx = makeOp(d, rows, in, out, {out, 1}, {in, 1}, false, 0, false, &scratch, at + ", input gradient");
          // the declared input-gradient columns of the first layer alone: delta W[:, c0 .. c0+n),
          // from a dense copy of those weight columns (oneDNN 2.6's brgemm takes no weights with
          // a leading dimension above their width; it would fall back to gemm:jit, which
          // allocates inside every call)
          if (l == 0 && shape_.dx_count > 0) {
            const memory::dim nc = shape_.dx_count;
            ly.dxc =
                makeOp(d, rows, nc, out, {out, 1}, {nc, 1}, false, 0, false, &scratch, at + ", input-gradient columns");
            ly.has_dxc = true;
          }
          ly.valid = true;
        }
        e.layers.push_back(std::move(ly));
      }
      e.scratch.assign(scratch + 64, 0);
      void* sp = alignedScratch(e);
      for (Layer& ly : e.layers) {
        if (!ly.valid) continue;
        for (Op* op : {&ly.fwd, &ly.dw, &ly.dx}) op->mems.back().set_data_handle(sp);
        if (ly.has_dxc) ly.dxc.mems.back().set_data_handle(sp);
      }
      if (shape_.dx_count > 0) {
        const size_t n = static_cast<size_t>(shape_.sizes[1]) * shape_.dx_count;
        if (bf16_) {
          e.wcol_bf.assign(n, 0);
        } else {
          e.wcol.assign(n, 0.0f);
        }
      }
      if (bf16_) {
        e.wbf.assign(wtotal, 0);
        e.dbf.assign(static_cast<size_t>(rows) * maxw, 0);
        e.wsrc.assign(L, nullptr);
        e.wext.assign(L, nullptr);
      }
      e.stream = dnnl::stream(cpuEngine());
      entries_.push_back(std::move(e));
    }
  }

  int entry(int r0, int r1, int ldx) const override {
    if (ldx != shape_.sizes[0]) return -1;
    for (size_t i = 0; i < entries_.size(); ++i) {
      if (entries_[i].r0 == r0 && entries_[i].r1 == r1) return static_cast<int>(i);
    }
    return -1;
  }

  void forwardLayer(int ei, int l, const float* x, const float* w, const float* b, float* y,
                    const uint16_t* wbf) override {
    Entry& e = entries_[ei];
    Layer& ly = e.layers[l];
    const int rows = e.r1 - e.r0, in = shape_.sizes[l], out = shape_.sizes[l + 1];
    if (!bf16_) {
      ly.fwd.run(e.stream.get(), x, w, b, y);
      return;
    }
    uint16_t* xb = xbf_[l].data() + static_cast<size_t>(e.r0) * in;
    roundToBf16(x, xb, static_cast<size_t>(rows) * in);
    const uint16_t* wb = wbf;
    if (!wb) {
      uint16_t* own = e.wbf.data() + w_off_[l];
      roundToBf16(w, own, static_cast<size_t>(out) * in);
      wb = own;
    }
    e.wsrc[l] = w;
    e.wext[l] = wbf;
    ly.fwd.run(e.stream.get(), xb, wb, b, y);
  }

  void backwardLayer(int ei, int l, const float* delta, const float* x, const float* w, float* gw,
                     float* next) override {
    Entry& e = entries_[ei];
    Layer& ly = e.layers[l];
    const int rows = e.r1 - e.r0, in = shape_.sizes[l], out = shape_.sizes[l + 1];
    if (!bf16_) {
      if (gw) ly.dw.run(e.stream.get(), delta, x, nullptr, gw);
      if (next) ly.dx.run(e.stream.get(), delta, w, nullptr, next);
      return;
    }
    roundToBf16(delta, e.dbf.data(), static_cast<size_t>(rows) * out);
    if (gw) ly.dw.run(e.stream.get(), e.dbf.data(), xbf_[l].data() + static_cast<size_t>(e.r0) * in, nullptr, gw);
    if (next) {
      ly.dx.run(e.stream.get(), e.dbf.data(), bf16Weights(e, l, w), nullptr, next);
    }
  }

  void backwardInputColumns(int ei, const float* delta, const float* x, const float* w, float* gw,
                            float* dxc) override {
    Entry& e = entries_[ei];
    Layer& ly = e.layers[0];
    if (!ly.has_dxc) throw std::logic_error("oneDNN: backwardInputColumns on a shape without input-gradient columns");
    const int rows = e.r1 - e.r0, in = shape_.sizes[0], out = shape_.sizes[1];
    const size_t c0 = static_cast<size_t>(shape_.dx_first), nc = static_cast<size_t>(shape_.dx_count);
    if (!bf16_) {
      if (gw) ly.dw.run(e.stream.get(), delta, x, nullptr, gw);
      for (int k = 0; k < out; ++k) std::copy_n(w + k * static_cast<size_t>(in) + c0, nc, e.wcol.data() + k * nc);
      ly.dxc.run(e.stream.get(), delta, e.wcol.data(), nullptr, dxc);
      return;
    }
    roundToBf16(delta, e.dbf.data(), static_cast<size_t>(rows) * out);
    if (gw) ly.dw.run(e.stream.get(), e.dbf.data(), xbf_[0].data() + static_cast<size_t>(e.r0) * in, nullptr, gw);
    const uint16_t* wb = bf16Weights(e, 0, w);
    for (int k = 0; k < out; ++k) std::copy_n(wb + k * static_cast<size_t>(in) + c0, nc, e.wcol_bf.data() + k * nc);
    ly.dxc.run(e.stream.get(), e.dbf.data(), e.wcol_bf.data(), nullptr, dxc);
  }

  std::unique_ptr<MlpKernels> clone() const override {
    return std::make_unique<OneDnnKernels>(shape_, max_rows_, cfg_);
  }

  bool bf16() const override { return bf16_; }

  std::string describe() const override {
    std::string s = std::string("onednn ") + toString(cfg_.precision) + " rows";
    for (const Entry& e : entries_) s += " [" + std::to_string(e.r0) + "," + std::to_string(e.r1) + ")";
    if (!entries_.empty()) {
      for (const Layer& ly : entries_[0].layers) {
        if (ly.valid) s += " " + ly.fwd.impl + "/" + ly.dw.impl + "/" + ly.dx.impl;
        if (ly.has_dxc) s += "/" + ly.dxc.impl;
      }
    }
    return s;
  }

 private:
  struct Layer {
    Op fwd, dw, dx;
    Op dxc;  // layer 0 of a shape with input-gradient columns: those columns of delta W
    bool valid = false, has_dxc = false;
  };
  struct Entry {
    int r0 = 0, r1 = 0;
    std::vector<Layer> layers;
    std::vector<char> scratch;
    std::vector<uint16_t> wbf, dbf;     // bf16: this range's copy of the weights, of a delta
    std::vector<const float*> wsrc;     // bf16: whose weights the last forward used, per layer
    std::vector<const uint16_t*> wext;  // bf16: their rounding as the owner gave it (nullptr: in wbf)
    std::vector<float> wcol;            // input-gradient columns: their first-layer weights, dense
    std::vector<uint16_t> wcol_bf;      // the same in bf16
    dnnl::stream stream;
  };
  // bf16: layer l's weights w as the last forward of this entry used them (rounded here, or the
  // owner's rounding), rounded again if w are other weights than that forward's (a backward
  // without its forward; not in an update).
  const uint16_t* bf16Weights(Entry& e, int l, const float* w) {
    uint16_t* wb = e.wbf.data() + w_off_[l];
    if (e.wsrc[l] != w) {
      roundToBf16(w, wb, static_cast<size_t>(shape_.sizes[l + 1]) * shape_.sizes[l]);
      e.wsrc[l] = w;
      e.wext[l] = nullptr;
    }
    return e.wext[l] ? e.wext[l] : wb;
  }
  static void* alignedScratch(Entry& e) {
    const uintptr_t p = reinterpret_cast<uintptr_t>(e.scratch.data());
    return reinterpret_cast<void*>((p + 63) & ~uintptr_t(63));
  }

  MlpShape shape_;
  int max_rows_;
  GemmConfig cfg_;
  bool bf16_;
  std::vector<size_t> w_off_;
  std::vector<std::vector<uint16_t>> xbf_;  // bf16: each layer's input rows (row-indexed: ranges are disjoint)
  std::vector<Entry> entries_;
};

}  // namespace

bool inLibraryCall() { return t_in_library; }

namespace {
// "" where oneDNN builds a small bf16 matmul, else oneDNN's message
std::string oneDnnBf16Probe() {
  try {
    const memory::desc a({4, 4}, dt::bf16, tag::ab), c({4, 4}, dt::f32, tag::ab);
    const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(a, a, c), cpuEngine());
    const char* impl = pd.impl_info_str();
    return impl && *impl ? "" : "no implementation";
  } catch (const dnnl::error& e) {
    return statusCause(e.status) + " (" + e.what() + ")";
  }
}
}  // namespace

const std::string& bf16Unavailable() {
  static const std::string why = [] {
    const util::CpuFeatures& f = util::cpu();
    if (f.onednn_avx512) {
      const std::string probe = oneDnnBf16Probe();
      if (probe.empty()) return std::string();
      return "precision = bf16: oneDNN (ISA " + f.onednn_isa + ") could not build a bf16 matmul on " +
             util::cpuDescription() + ": " + probe + ". Use precision = fp32";
    }
    std::string s = "precision = bf16 needs oneDNN's AVX-512 kernels (oneDNN 2.6 has no bf16 matmul for AVX2), and ";
    if (!f.avx512f) {
      s += "this CPU lacks AVX-512 and AVX512_BF16: " + util::cpuDescription() + ". Use precision = fp32";
    } else {
      s += f.isa_limit_var + "=" + f.isa_limit + " limits oneDNN to " + f.onednn_isa + " on " + util::cpuDescription() +
           ". Use precision = fp32, or unset " + f.isa_limit_var;
    }
    return s;
  }();
  return why;
}

std::unique_ptr<MlpKernels> makeOneDnnKernels(const MlpShape& shape, int max_rows, const GemmConfig& resolved) {
  return std::make_unique<OneDnnKernels>(shape, max_rows, resolved);
}

namespace {
void checkF32(util::blas::Trans ta, util::blas::Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
              const float* b, int ldb, float beta, float* c, int ldc) {
  oneDnnSgemm(false, ta == util::blas::Trans::kYes, tb == util::blas::Trans::kYes, m, n, k, alpha, a, lda, b, ldb, beta,
              c, ldc);
}
void checkBf16(util::blas::Trans ta, util::blas::Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
               const float* b, int ldb, float beta, float* c, int ldc) {
  oneDnnSgemm(true, ta == util::blas::Trans::kYes, tb == util::blas::Trans::kYes, m, n, k, alpha, a, lda, b, ldb, beta,
              c, ldc);
}

// The small cases of util::blas::checkSgemm through oneDNN matmul: fp32 within 1e-4, bf16
// within the bf16 bound.
std::string oneDnnSelfCheck(const GemmConfig& r) {
  std::string problem;
  try {
    problem = r.precision == Precision::kBf16
                  ? util::blas::checkSgemm(&checkBf16, util::blas::kBf16Tolerance, util::blas::kBf16TolerancePerTerm,
                                           "oneDNN bf16 matmul")
                  : util::blas::checkSgemm(&checkF32, 1e-4, 0, "oneDNN f32 matmul");
  } catch (const std::exception& e) {
    // it did not compute at all (oneDNN refused a primitive): its message names shape, ISA, cause
    return std::string(e.what()) + ". Refusing to train. Use gemm_backend = openblas and precision = fp32";
  }
  if (problem.empty()) return "";
  return "oneDNN (ISA " + util::cpu().onednn_isa + ") computes wrong results in " + toString(r.precision) + ": " +
         problem + ". Refusing to train. Use gemm_backend = openblas and precision = fp32";
}
}  // namespace

GemmBackendRecord oneDnnBackend() {
  GemmBackendRecord b;
  b.name = gemm_backend::kOneDnn;
  b.bf16 = true;
  b.unavailable = [](Precision p) { return p == Precision::kBf16 ? bf16Unavailable() : std::string(); };
  b.self_check = oneDnnSelfCheck;
  b.make = makeOneDnnKernels;
  return b;
}

void oneDnnSgemm(bool bf16, bool ta, bool tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
                 int ldb, float beta, float* c, int ldc) {
  dnnl::engine& eng = cpuEngine();
  const dt d = bf16 ? dt::bf16 : dt::f32;
  const memory::desc amd({m, k}, d, ta ? memory::dims{1, lda} : memory::dims{lda, 1});
  const memory::desc bmd({k, n}, d, tb ? memory::dims{1, ldb} : memory::dims{ldb, 1});
  const memory::desc cmd({m, n}, dt::f32, memory::dims{ldc, 1});
  dnnl::primitive_attr attr;
  if (alpha != 1.0f) attr.set_output_scales(0, {alpha});
  if (beta != 0.0f) {
    dnnl::post_ops po;
    po.append_sum(beta);
    attr.set_post_ops(po);
  }
  dnnl::matmul::primitive_desc pd;
  try {
    pd = dnnl::matmul::primitive_desc(dnnl::matmul::desc(amd, bmd, cmd), attr, eng);
  } catch (const dnnl::error& e) {
    buildFailed(e, d, m, n, k, "a one-off GEMM");
  }
  const size_t na = static_cast<size_t>(ta ? k : m) * lda, nb = static_cast<size_t>(tb ? n : k) * ldb;
  std::vector<uint16_t> ab, bb;
  const void* ap = a;
  const void* bp = b;
  if (bf16) {
    ab.resize(na);
    bb.resize(nb);
    roundToBf16(a, ab.data(), na);
    roundToBf16(b, bb.data(), nb);
    ap = ab.data();
    bp = bb.data();
  }
  memory am(amd, eng, const_cast<void*>(ap)), bm(bmd, eng, const_cast<void*>(bp)), cm(cmd, eng, c);
  dnnl::stream s(eng);
  const dnnl_exec_arg_t args[] = {{DNNL_ARG_SRC, am.get()}, {DNNL_ARG_WEIGHTS, bm.get()}, {DNNL_ARG_DST, cm.get()}};
  dnnl::matmul prim(pd);
  execute(prim.get(), s.get(), 3, args);
}

double oneDnnPeakGflops(bool bf16, int n, int reps) {
  size_t scratch = 0;
  Op op = makeOp(bf16 ? dt::bf16 : dt::f32, n, n, n, {n, 1}, {n, 1}, false, 0, false, &scratch, "the peak's matmul");
  std::vector<char> sp(scratch + 64);
  op.mems.back().set_data_handle(sp.data());
  const size_t nn = static_cast<size_t>(n) * n;
  std::vector<float> a(nn), b(nn), c(nn);
  for (size_t i = 0; i < nn; ++i) {
    a[i] = static_cast<float>(i % 7) * 0.25f - 0.75f;
    b[i] = static_cast<float>(i % 5) * 0.25f - 0.5f;
  }
  std::vector<uint16_t> ab(nn), bb(nn);
  roundToBf16(a.data(), ab.data(), nn);
  roundToBf16(b.data(), bb.data(), nn);
  const void* ap = bf16 ? static_cast<const void*>(ab.data()) : a.data();
  const void* bp = bf16 ? static_cast<const void*>(bb.data()) : b.data();
  dnnl::stream s(cpuEngine());
  op.run(s.get(), ap, bp, nullptr, c.data());
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) op.run(s.get(), ap, bp, nullptr, c.data());
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return 2.0 * n * static_cast<double>(n) * n * reps / sec / 1e9;
}

}  // namespace cemsac::nn
