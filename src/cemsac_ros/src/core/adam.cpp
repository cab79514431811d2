#include "cemsac/nn/adam.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cemsac/util/binary_io.hpp"
#include "core_support.hpp"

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
// The elementwise Adam update over [begin, end) with g = g0 (+ g1); restrict-qualified and
// branch-free so that it vectorises.
template <class S, bool kTwo>
void adamLoop(S* __restrict p, S* __restrict m, S* __restrict v, const S* __restrict g0, const S* __restrict g1,
              size_t begin, size_t end, S b1, S c1, S b2, S c2, S ss, S bc2, S eps) {
  for (size_t i = begin; i < end; ++i) {
    const S g = kTwo ? g0[i] + g1[i] : g0[i];
    const S mi = m[i] * b1 + g * c1;
    const S vi = v[i] * b2 + c2 * g * g;
    m[i] = mi;
    v[i] = vi;
    p[i] -= ss * mi / (std::sqrt(vi) / bc2 + eps);
  }
}
}  // namespace

template <class S>
void AdamT<S>::applyRange(S* params, const S* const* grads, int num_grads, size_t begin, size_t end) {
  const S b1 = beta1_, c1 = one_minus_beta1_, b2 = beta2_, c2 = one_minus_beta2_;
  const S ss = step_size_, bc2 = bc2_sqrt_, eps = eps_;
  if (num_grads == 1) {
    adamLoop<S, false>(params, m_.data(), v_.data(), grads[0], grads[0], begin, end, b1, c1, b2, c2, ss, bc2, eps);
  } else if (num_grads == 2) {
    adamLoop<S, true>(params, m_.data(), v_.data(), grads[0], grads[1], begin, end, b1, c1, b2, c2, ss, bc2, eps);
  } else {
    // more than two thread slots: sum in slot order, one element at a time
    S* __restrict m = m_.data();
    S* __restrict v = v_.data();
    for (size_t i = begin; i < end; ++i) {
      S g = grads[0][i];
      for (int k = 1; k < num_grads; ++k) g += grads[k][i];
      m[i] = m[i] * b1 + g * c1;
      v[i] = v[i] * b2 + c2 * g * g;
      params[i] -= ss * m[i] / (std::sqrt(v[i]) / bc2 + eps);
    }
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
  io::writeHeader(os, "CSADAM", 1);
  io::writePod<uint32_t>(os, sizeof(S));
  io::writePod<int64_t>(os, t_);
  io::writePod<double>(os, config_.lr);
  io::writeVector(os, m_);
  io::writeVector(os, v_);
}

template <class S>
void AdamT<S>::load(std::istream& is) {
  io::readHeader(is, "CSADAM", 1, "Adam");
  io::readExpect<uint32_t>(is, sizeof(S), "Adam: scalar size in bytes");
  const int64_t t = io::readPod<int64_t>(is, "Adam: step count");
  const double lr = io::readPod<double>(is, "Adam: learning rate");
  std::vector<S> m(m_.size()), v(v_.size());
  io::readArray(is, m.data(), m.size(), "Adam: first moments");
  io::readArray(is, v.data(), v.size(), "Adam: second moments");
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
