#include "cemsac/nn/adam.hpp"

#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/gemm/bf16.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "../core_support.hpp"
#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/cpu.hpp"

namespace cemsac::nn {

namespace {
using detail::numberText;
}  // namespace

void AdamConfig::validate(const std::string& owner) const {
  if (!(lr > 0) || !std::isfinite(lr)) {
    throw std::invalid_argument(owner + ".lr = " + numberText(lr) +
                                " is invalid; use a finite value > 0 (PyTorch default 1e-3)");
  }
  if (!(beta1 >= 0 && beta1 < 1)) {
    throw std::invalid_argument(owner + ".beta1 = " + numberText(beta1) +
                                " is invalid; use a value in [0, 1) (default 0.9)");
  }
  if (!(beta2 >= 0 && beta2 < 1)) {
    throw std::invalid_argument(owner + ".beta2 = " + numberText(beta2) +
                                " is invalid; use a value in [0, 1) (default 0.999)");
  }
  if (!(eps > 0) || !std::isfinite(eps)) {
    throw std::invalid_argument(owner + ".eps = " + numberText(eps) +
                                " is invalid; use a finite value > 0 (default 1e-8)");
  }
}

template <class S>
AdamT<S>::AdamT(size_t n, const AdamConfig& config) : config_(config), m_(n, S(0)), v_(n, S(0)) {
  config_.validate();
}

template <class S>
void AdamT<S>::setLearningRate(double lr) {
  AdamConfig c = config_;
  c.lr = lr;
  c.validate();
  config_ = c;
}

template <class S>
void AdamT<S>::beginStep() {
  ++t_;
  const double bc1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  step_size_ = static_cast<S>(config_.lr / bc1);
  bc2_sqrt_ = static_cast<S>(std::sqrt(bc2));
  beta1_ = static_cast<S>(config_.beta1);
  one_minus_beta1_ = static_cast<S>(1.0 - config_.beta1);
  beta2_ = static_cast<S>(config_.beta2);
  one_minus_beta2_ = static_cast<S>(1.0 - config_.beta2);
  eps_ = static_cast<S>(config_.eps);
}

namespace {
// The step's coefficients, as S.
template <class S>
struct Coef {
  S b1, c1, b2, c2, ss, bc2, eps, keep, mix;
};

// Where one pass writes: the moments, the parameters, and optionally the target and the bf16
// roundings of both.
template <class S>
struct Out {
  S *p, *m, *v, *t;
  uint16_t *pb, *tb;
};

// One fused pass over n elements: g = g0 (+ g1), m, v and p updated, then (kPolyak) the target
// t = keep t + mix p, then (kRound) the bf16 roundings of p (and t). The formula is written
// exactly as the header states it, each product and sum in that order; the file is compiled with
// -ffp-contract=off, so no build fuses a multiply-add, and sqrt and division are IEEE-exact in
// every build: the generic and the AVX-512 builds below give the same bits. A plain loop, not
// Eigen: Eigen's packet width is fixed when a file is compiled (SSE2 here, the core targets
// plain x86-64), and a target attribute cannot widen it; the compiler vectorises this loop at the
// width of the build it is in.
// (The arrays are restrict parameters, not struct members: g++ honours restrict on parameters,
// and without it the six outputs need more runtime alias checks than it versions a loop for.)
template <class S, int NG, bool kPolyak, bool kRound>
[[gnu::always_inline]] inline void adamArrays(S* __restrict p, S* __restrict m, S* __restrict v, S* __restrict t,
                                              uint16_t* __restrict pb, uint16_t* __restrict tb, const S* __restrict g0,
                                              const S* __restrict g1, size_t n, const Coef<S>& coef) {
  const Coef<S> c = coef;
  for (size_t i = 0; i < n; ++i) {
    const S g = NG == 2 ? g0[i] + g1[i] : g0[i];
    const S mi = m[i] * c.b1 + g * c.c1;
    const S vi = v[i] * c.b2 + c.c2 * g * g;
    const S pi = p[i] - c.ss * mi / (std::sqrt(vi) / c.bc2 + c.eps);
    m[i] = mi;
    v[i] = vi;
    p[i] = pi;
    if constexpr (kRound) pb[i] = toBf16Bits(pi);
    if constexpr (kPolyak) {
      const S ti = t[i] * c.keep + c.mix * pi;
      t[i] = ti;
      if constexpr (kRound) tb[i] = toBf16Bits(ti);
    }
  }
}

template <class S, int NG, bool kPolyak, bool kRound>
[[gnu::always_inline]] inline void adamLoop(const Out<S>& o, const S* g0, const S* g1, size_t n, const Coef<S>& c) {
  adamArrays<S, NG, kPolyak, kRound>(o.p, o.m, o.v, o.t, o.pb, o.tb, g0, g1, n, c);
}

using FloatLoop = void (*)(const Out<float>&, const float*, const float*, size_t, const Coef<float>&);

// The float loop in an AVX-512 build (16 lanes; Adam walks every parameter of both critics and the
// actor once per update, about 10 % of a Humanoid-v3 bf16 update at SSE2 width) and a generic one.
template <int NG, bool kPolyak, bool kRound>
__attribute__((target("avx512f"))) void adamAvx512(const Out<float>& o, const float* g0, const float* g1, size_t n,
                                                   const Coef<float>& c) {
  adamLoop<float, NG, kPolyak, kRound>(o, g0, g1, n, c);
}
template <int NG, bool kPolyak, bool kRound>
void adamGeneric(const Out<float>& o, const float* g0, const float* g1, size_t n, const Coef<float>& c) {
  adamLoop<float, NG, kPolyak, kRound>(o, g0, g1, n, c);
}

// util::useAvx512(): the CPU has AVX-512 and no ONEDNN_MAX_CPU_ISA limit rules it out (so CI's
// AVX2 pass on an AVX-512 machine runs the generic build, as an AVX2-only CPU does)
bool cpuHasAvx512f() {
  static const bool yes = cemsac::util::useAvx512();
  return yes;
}

template <int NG, bool kPolyak, bool kRound>
FloatLoop floatLoop(bool vectorised) {
  return vectorised && cpuHasAvx512f() ? &adamAvx512<NG, kPolyak, kRound> : &adamGeneric<NG, kPolyak, kRound>;
}

template <int NG, bool kPolyak>
FloatLoop floatLoop(bool round, bool vectorised) {
  return round ? floatLoop<NG, kPolyak, true>(vectorised) : floatLoop<NG, kPolyak, false>(vectorised);
}

// S = float: the build chosen above; double (the gradient checks; never rounded): the generic code.
template <class S>
void adamPass(const Out<S>& o, const S* g0, const S* g1, size_t n, const Coef<S>& c, bool vectorised) {
  if constexpr (std::is_same_v<S, float>) {
    const bool r = o.pb != nullptr;
    const FloatLoop f = g1 ? (o.t ? floatLoop<2, true>(r, vectorised) : floatLoop<2, false>(r, vectorised))
                           : (o.t ? floatLoop<1, true>(r, vectorised) : floatLoop<1, false>(r, vectorised));
    f(o, g0, g1, n, c);
  } else {
    (void)vectorised;
    if (g1) {
      o.t ? adamLoop<S, 2, true, false>(o, g0, g1, n, c) : adamLoop<S, 2, false, false>(o, g0, g1, n, c);
    } else {
      o.t ? adamLoop<S, 1, true, false>(o, g0, g1, n, c) : adamLoop<S, 1, false, false>(o, g0, g1, n, c);
    }
  }
}

// More than two gradient buffers: summed in slot order into a block on the stack, then the
// one-buffer pass on the block (elementwise, so the block size changes no bit).
constexpr size_t kSumBlock = 512;
}  // namespace

template <class S>
void AdamT<S>::applyRange(S* params, const S* const* grads, int num_grads, size_t begin, size_t end, bool vectorised) {
  applyRangeWith(params, grads, num_grads, begin, end, AdamAlso<S>(), vectorised);
}

template <class S>
void AdamT<S>::applyRangeWith(S* params, const S* const* grads, int num_grads, size_t begin, size_t end,
                              const AdamAlso<S>& also, bool vectorised) {
  if (begin >= end) return;
  if (also.params_bf16 && (!std::is_same_v<S, float> || (also.target && !also.target_bf16))) {
    throw std::logic_error(
        "Adam: a bf16 rounding is for float parameters, and with a target it needs the target's rounding too");
  }
  const Coef<S> c{beta1_,
                  one_minus_beta1_,
                  beta2_,
                  one_minus_beta2_,
                  step_size_,
                  bc2_sqrt_,
                  eps_,
                  static_cast<S>(1.0 - also.tau),
                  static_cast<S>(also.tau)};
  auto out = [&](size_t i) {
    return Out<S>{params + i,
                  m_.data() + i,
                  v_.data() + i,
                  also.target ? also.target + i : nullptr,
                  also.params_bf16 ? also.params_bf16 + i : nullptr,
                  also.params_bf16 && also.target ? also.target_bf16 + i : nullptr};
  };
  if (num_grads <= 2) {
    adamPass<S>(out(begin), grads[0] + begin, num_grads == 2 ? grads[1] + begin : nullptr, end - begin, c, vectorised);
    return;
  }
  S gsum[kSumBlock];
  for (size_t i = begin; i < end; i += kSumBlock) {
    const size_t n = std::min(kSumBlock, end - i);
    for (size_t j = 0; j < n; ++j) gsum[j] = grads[0][i + j];
    for (int k = 1; k < num_grads; ++k) {
      for (size_t j = 0; j < n; ++j) gsum[j] += grads[k][i + j];
    }
    adamPass<S>(out(i), gsum, nullptr, n, c, vectorised);
  }
}

template <class S>
void AdamT<S>::step(S* params, const S* grad) {
  beginStep();
  const S* g[1] = {grad};
  applyRange(params, g, 1, 0, m_.size());
}

template <class S>
void AdamT<S>::reset() {
  std::fill(m_.begin(), m_.end(), S(0));
  std::fill(v_.begin(), v_.end(), S(0));
  t_ = 0;
}

template <class S>
void AdamT<S>::save(std::ostream& os) const {
  util::io::writeHeader(os, "CSADAM", 1);
  util::io::writePod<uint32_t>(os, sizeof(S));
  util::io::writePod<int64_t>(os, t_);
  util::io::writePod<double>(os, config_.lr);
  util::io::writeVector(os, m_);
  util::io::writeVector(os, v_);
}

template <class S>
void AdamT<S>::load(std::istream& is) {
  util::io::readHeader(is, "CSADAM", 1, "Adam");
  util::io::readExpect<uint32_t>(is, sizeof(S), "Adam: scalar size in bytes");
  const int64_t t = util::io::readPod<int64_t>(is, "Adam: step count");
  const double lr = util::io::readPod<double>(is, "Adam: learning rate");
  std::vector<S> m(m_.size()), v(v_.size());
  util::io::readArray(is, m.data(), m.size(), "Adam: first moments");
  util::io::readArray(is, v.data(), v.size(), "Adam: second moments");
  if (t < 0) throw std::runtime_error("Adam: checkpoint has a negative step count");
  // commit only after everything was read
  t_ = t;
  config_.lr = lr;
  m_.swap(m);
  v_.swap(v);
}

template class AdamT<float>;
template class AdamT<double>;

}  // namespace cemsac::nn
