#include "cemsac/rl/critic.hpp"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include "cemsac/nn/gemm/bf16.hpp"
#include "cemsac/util/binary_io.hpp"

namespace cemsac::rl {

template <class S>
void polyakUpdate(S* target, const S* online, size_t begin, size_t end, double tau) {
  const S keep = static_cast<S>(1.0 - tau), mix = static_cast<S>(tau);
  for (size_t i = begin; i < end; ++i) target[i] = target[i] * keep + mix * online[i];
}

template <class S>
TwinCriticT<S>::TwinCriticT(int obs_dim, int act_dim, const std::vector<int>& hidden, int max_rows, int slots,
                            const nn::AdamConfig& adam, nn::Activation activation, const nn::GemmConfig& gemm)
    : obs_dim_(obs_dim),
      act_dim_(act_dim),
      net_(obs_dim + act_dim, hidden, 1, activation),
      params_(2 * net_.paramCount(), S(0)),
      target_(2 * net_.paramCount(), S(0)),
      adam_(2 * net_.paramCount(), adam),
      // backwardActions() asks for the action columns of the input gradient only
      ws1_(net_, max_rows, gemm, obs_dim, act_dim),
      ws2_(net_, max_rows, gemm, obs_dim, act_dim),
      dact2_(static_cast<size_t>(max_rows) * act_dim, S(0)) {
  if (obs_dim <= 0 || act_dim <= 0) {
    throw std::invalid_argument("TwinCritic: obs_dim = " + std::to_string(obs_dim) +
                                ", act_dim = " + std::to_string(act_dim) + "; both must be > 0");
  }
  if (slots < 1 || slots > kMaxSlots) {
    throw std::invalid_argument("TwinCritic: slots = " + std::to_string(slots) + " is invalid; use 1 to " +
                                std::to_string(kMaxSlots));
  }
  grads_.assign(slots, std::vector<S>(2 * net_.paramCount(), S(0)));
  if (ws1_.bf16()) {
    // zeros round to zeros: the roundings match the (zero) parameters from here on
    rounded_.assign(2 * net_.paramCount(), 0);
    rounded_target_.assign(2 * net_.paramCount(), 0);
    keep_rounded_ = true;
  }
}

template <class S>
void TwinCriticT<S>::roundAll() {
  if constexpr (std::is_same_v<S, float>) {
    if (!keep_rounded_) return;
    nn::roundToBf16(params_.data(), rounded_.data(), params_.size());
    nn::roundToBf16(target_.data(), rounded_target_.data(), target_.size());
  }
}

template <class S>
void TwinCriticT<S>::initialize(nn::Init init, Rng& rng) {
  net_.initialize(params_.data(), init, rng);
  net_.initialize(params_.data() + paramCount(), init, rng);
  copyOnlineToTarget();
}

template <class S>
void TwinCriticT<S>::copyOnlineToTarget() {
  std::copy(params_.begin(), params_.end(), target_.begin());
  roundAll();
}

template <class S>
void TwinCriticT<S>::forwardOne(int k, bool target, const S* x, int r0, int r1, S* q) {
  const size_t off = k * paramCount();
  const S* p = (target ? target_.data() : params_.data()) + off;
  const uint16_t* rounded = keep_rounded_ ? (target ? rounded_target_.data() : rounded_.data()) + off : nullptr;
  nn::MlpWorkspace<S>& ws = k == 0 ? ws1_ : ws2_;
  net_.forward(p, x, inputSize(), r0, r1, ws, rounded);
  const S* o = ws.output();
  for (int r = r0; r < r1; ++r) q[r] = o[r];
}

template <class S>
void TwinCriticT<S>::backwardParamsOne(int k, const S* x, int r0, int r1, const S* dq, S* grad) {
  nn::MlpWorkspace<S>& ws = k == 0 ? ws1_ : ws2_;
  S* d = ws.outputGrad();
  for (int r = r0; r < r1; ++r) d[r] = dq[r];
  net_.backward(params_.data() + k * paramCount(), x, inputSize(), r0, r1, ws, grad, nullptr, 0, 0, 0);
}

template <class S>
void TwinCriticT<S>::backwardActionsOne(int k, const S* x, int r0, int r1, const S* dq, S* dact) {
  nn::MlpWorkspace<S>& ws = k == 0 ? ws1_ : ws2_;
  S* d = ws.outputGrad();
  for (int r = r0; r < r1; ++r) d[r] = dq[r];
  net_.backward(params_.data() + k * paramCount(), x, inputSize(), r0, r1, ws, nullptr, dact, act_dim_, obs_dim_,
                act_dim_);
}

template <class S>
void TwinCriticT<S>::forward(bool target, const S* x, int r0, int r1, S* q1, S* q2) {
  forwardOne(0, target, x, r0, r1, q1);
  if (q2) forwardOne(1, target, x, r0, r1, q2);
}

template <class S>
void TwinCriticT<S>::backwardParams(const S* x, int r0, int r1, const S* dq1, const S* dq2, int slot) {
  S* g = grads_[slot].data();
  backwardParamsOne(0, x, r0, r1, dq1, g);
  backwardParamsOne(1, x, r0, r1, dq2, g + paramCount());
}

template <class S>
void TwinCriticT<S>::backwardActions(const S* x, int r0, int r1, const S* dq1, const S* dq2, S* dact) {
  const int A = act_dim_;
  backwardActionsOne(0, x, r0, r1, dq1, dact);
  if (dq2) {
    backwardActionsOne(1, x, r0, r1, dq2, dact2_.data());
    for (size_t i = static_cast<size_t>(r0) * A; i < static_cast<size_t>(r1) * A; ++i) dact[i] += dact2_[i];
  }
}

template <class S>
void TwinCriticT<S>::stepRange(size_t begin, size_t end, int num_slots, double tau) {
  const S* g[kMaxSlots];
  const int n = std::min<int>(num_slots, kMaxSlots);
  for (int k = 0; k < n; ++k) g[k] = grads_[k].data();
  nn::AdamAlso<S> also;
  also.target = target_.data();
  also.tau = tau;
  if (keep_rounded_) {
    also.params_bf16 = rounded_.data();
    also.target_bf16 = rounded_target_.data();
  }
  adam_.applyRangeWith(params_.data(), g, n, begin, end, also);
}

template <class S>
void TwinCriticT<S>::polyakRange(size_t begin, size_t end, double tau) {
  polyakUpdate(target_.data(), params_.data(), begin, end, tau);
  if constexpr (std::is_same_v<S, float>) {
    if (keep_rounded_ && begin < end)
      nn::roundToBf16(target_.data() + begin, rounded_target_.data() + begin, end - begin);
  }
}

template <class S>
void TwinCriticT<S>::save(std::ostream& os) const {
  util::io::writeHeader(os, "CSTWINQ", 1);
  util::io::writePod<uint32_t>(os, sizeof(S));
  util::io::writePod<int32_t>(os, obs_dim_);
  util::io::writePod<int32_t>(os, act_dim_);
  util::io::writeVector(os, net_.hiddenSizes());
  util::io::writeVector(os, params_);
  util::io::writeVector(os, target_);
  adam_.save(os);
}

template <class S>
void TwinCriticT<S>::load(std::istream& is) {
  util::io::readHeader(is, "CSTWINQ", 1, "TwinCritic");
  util::io::readExpect<uint32_t>(is, sizeof(S), "TwinCritic: scalar size in bytes");
  util::io::readExpect<int32_t>(is, obs_dim_, "TwinCritic: obs_dim");
  util::io::readExpect<int32_t>(is, act_dim_, "TwinCritic: act_dim");
  const auto hidden = util::io::readVector<int>(is, 64, "TwinCritic: hidden sizes");
  if (hidden != net_.hiddenSizes()) {
    throw std::runtime_error("TwinCritic: checkpoint hidden sizes differ from this object's");
  }
  std::vector<S> p(params_.size()), t(target_.size());
  util::io::readArray(is, p.data(), p.size(), "TwinCritic: parameters");
  util::io::readArray(is, t.data(), t.size(), "TwinCritic: target parameters");
  adam_.load(is);
  params_.swap(p);
  target_.swap(t);
  roundAll();
}

template class TwinCriticT<float>;
template class TwinCriticT<double>;
template void polyakUpdate<float>(float*, const float*, size_t, size_t, double);
template void polyakUpdate<double>(double*, const double*, size_t, size_t, double);

}  // namespace cemsac::rl
