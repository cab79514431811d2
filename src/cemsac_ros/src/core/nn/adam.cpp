#include "cemsac/nn/adam.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "../core_support.hpp"
#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/eigen_maps.hpp"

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
// Elements per block: the update is three array assignments (m, v, then p), so the range is
// walked in blocks whose p, m, v and g stay in L1 between them; elementwise, so the block size
// does not change a bit of the result.
constexpr size_t kAdamBlock = 512;

// The Adam update of one block with the gradient expression g (a map, or a sum of maps).
template <class S, class G>
void adamBlock(maps::Vec<S> p, maps::Vec<S> m, maps::Vec<S> v, const G& g, S b1, S c1, S b2, S c2, S ss, S bc2, S eps) {
  m = m * b1 + g * c1;
  v = v * b2 + c2 * g * g;
  p -= ss * m / (v.unaryExpr(maps::StdSqrt()) / bc2 + eps);
}
}  // namespace

template <class S>
void AdamT<S>::applyRange(S* params, const S* const* grads, int num_grads, size_t begin, size_t end) {
  const S b1 = beta1_, c1 = one_minus_beta1_, b2 = beta2_, c2 = one_minus_beta2_;
  const S ss = step_size_, bc2 = bc2_sqrt_, eps = eps_;
  // more than two thread slots: the gradients summed in slot order into a block on the stack
  Eigen::Array<S, static_cast<int>(kAdamBlock), 1> gsum;
  for (size_t i = begin; i < end; i += kAdamBlock) {
    const Eigen::Index n = static_cast<Eigen::Index>(std::min(kAdamBlock, end - i));
    maps::Vec<S> p = maps::vec(params + i, n), m = maps::vec(m_.data() + i, n), v = maps::vec(v_.data() + i, n);
    const maps::ConstVec<S> g0 = maps::vec(grads[0] + i, n);
    if (num_grads == 1) {
      adamBlock<S>(p, m, v, g0, b1, c1, b2, c2, ss, bc2, eps);
    } else if (num_grads == 2) {
      adamBlock<S>(p, m, v, g0 + maps::vec(grads[1] + i, n), b1, c1, b2, c2, ss, bc2, eps);
    } else {
      auto g = gsum.head(n);
      g = g0;
      for (int k = 1; k < num_grads; ++k) g += maps::vec(grads[k] + i, n);
      adamBlock<S>(p, m, v, g, b1, c1, b2, c2, ss, bc2, eps);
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
