#include "cemsac/rl/td3.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "../core_support.hpp"
#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/eigen_maps.hpp"

namespace cemsac::rl {

namespace {

using detail::numberText;

void fail(const std::string& field, const std::string& value, const std::string& allowed) {
  throw std::invalid_argument("Td3Config." + field + " = " + value + " is invalid; " + allowed);
}

nn::AdamConfig adamLr(double lr) {
  nn::AdamConfig c;
  c.lr = lr;
  return c;
}

int checkedThreads(const Td3Config& c) {
  c.validate();
  return c.threads;
}

using detail::copyRows;

}  // namespace

void Td3Config::validate() const {
  detail::checkOffPolicyConfig(*this, fail, "default", "100");
  if (!(policy_noise >= 0) || !std::isfinite(policy_noise)) {
    fail("policy_noise", numberText(policy_noise),
         "use a finite value >= 0, a fraction of the box half-width (default 0.2)");
  }
  if (!(noise_clip >= 0) || !std::isfinite(noise_clip)) {
    fail("noise_clip", numberText(noise_clip),
         "use a finite value >= 0, a fraction of the box half-width (default 0.5)");
  }
  detail::checkOffPolicyThreads(threads, fail, "");
}

template <class S>
Td3T<S>::Td3T(int obs_dim, const ActionBox& box, const Td3Config& config, Rng& init_rng)
    : obs_dim_(obs_dim),
      act_dim_(box.dim()),
      config_(config),
      actor_(obs_dim, box, config.hidden, config.actor_activation),
      actor_params_(actor_.paramCount(), S(0)),
      actor_target_(actor_.paramCount(), S(0)),
      actor_grads_(checkedThreads(config), std::vector<S>(actor_.paramCount(), S(0))),
      actor_adam_(actor_.paramCount(), adamLr(config.actor_lr)),
      critic_(obs_dim, box.dim(), config.hidden, config.batch_size, config.threads, adamLr(config.critic_lr),
              config.gamma, config.tau, config.critic_activation, config.gemm.withThreads(config.threads)),
      ws_target_(actor_, config.batch_size, config.gemm.withThreads(config.threads)),
      ws_actor_(actor_, config.batch_size, config.gemm.withThreads(config.threads)) {
  const size_t B = config.batch_size, A = act_dim_, W = obs_dim + act_dim_;
  noise_.assign(B * A, S(0));
  for (int j = 0; j < act_dim_; ++j) {
    low_.push_back(static_cast<S>(box.low[j]));
    high_.push_back(static_cast<S>(box.high[j]));
    half_.push_back(static_cast<S>(box.halfWidth(j)));
  }
  xp_.assign(B * W, S(0));
  dact_.assign(B * A, S(0));
  partial_.resize(config.threads);
  actor_.initialize(actor_params_.data(), config.init, init_rng);
  actor_target_ = actor_params_;
  critic_.initialize(config.init, init_rng);
}

template <class S>
Td3T<S>::~Td3T() = default;

template <class S>
void Td3T<S>::setActorParameters(const S* genome) {
  std::copy(genome, genome + actor_params_.size(), actor_params_.begin());
  std::copy(genome, genome + actor_target_.size(), actor_target_.begin());
}

template <class S>
void Td3T<S>::checkBatch(const BatchView<S>& b) const {
  detail::checkBatch(b, config_.batch_size, obs_dim_, act_dim_, "Td3", "Td3Config.batch_size");
}

// Rows [r0, r1) of the critics' target input [s' | a']: the smoothed target action
// a' = clamp(pi'(s') + clip(sigma h n, -c h, c h), low, high).
template <class S>
void Td3T<S>::targetActions(const BatchView<S>& b, int r0, int r1) {
  const int O = obs_dim_, A = act_dim_, W = O + A;
  S* an = critic_.targetInput() + O;
  actor_.forward(actor_target_.data(), b.next_obs, O, r0, r1, ws_target_, an, W);
  const S sigma = static_cast<S>(config_.policy_noise), clip = static_cast<S>(config_.noise_clip);
  // per action dimension: the noise scale and clip in units of the box's half-width, and the box
  const auto half = util::maps::rowVec(half_.data(), A), lo = util::maps::rowVec(low_.data(), A),
             hi = util::maps::rowVec(high_.data(), A);
  const auto c = clip * half;
  for (int r = r0; r < r1; ++r) {  // row by row: lazy expressions over maps, no temporary
    const auto noise = sigma * half * util::maps::rowVec(noise_.data() + static_cast<size_t>(r) * A, A);
    auto act = util::maps::rowVec(an + static_cast<size_t>(r) * W, A);
    // clamps as selects: a NaN (a diverged target actor) stays a NaN for the trainer's checks,
    // where min/max could replace it by a bound
    act += (noise < -c).select(-c, (noise > c).select(c, noise));
    act = (act < lo).select(lo, (act > hi).select(hi, act));
  }
}

template <class S>
void Td3T<S>::actorRows(const BatchView<S>& b, int r0, int r1, int slot) {
  const int O = obs_dim_, A = act_dim_, W = O + A;
  Partial& part = partial_[slot];
  part.actor_loss = 0;
  if (r0 >= r1) {
    std::fill(actor_grads_[slot].begin(), actor_grads_[slot].end(), S(0));
    return;
  }
  copyRows(b.obs, O, xp_.data(), W, O, r0, r1);
  actor_.forward(actor_params_.data(), b.obs, O, r0, r1, ws_actor_, xp_.data() + O, W);
  S *q1 = critic_.q1(), *dq1 = critic_.dq1();
  critic_.twin().forward(false, xp_.data(), r0, r1, q1, nullptr);
  // L = -mean Q1(s, pi(s))
  const S inv_b = S(1) / static_cast<S>(b.size);
  double loss = 0;
  for (int r = r0; r < r1; ++r) {
    dq1[r] = -inv_b;
    loss -= q1[r];
  }
  critic_.twin().backwardActions(xp_.data(), r0, r1, dq1, nullptr, dact_.data());
  actor_.backward(actor_params_.data(), b.obs, O, r0, r1, ws_actor_, dact_.data(), A, actor_grads_[slot].data());
  part.actor_loss = loss / b.size;
}

template <class S>
Td3CriticStats Td3T<S>::updateCritic(const BatchView<S>& b, Rng& rng) {
  checkBatch(b);
  const int B = b.size, A = act_dim_;
  for (int i = 0; i < B * A; ++i) noise_[i] = static_cast<S>(rng.normal());
  auto target_actions = [&](int r0, int r1) { targetActions(b, r0, r1); };
  critic_.update(b, target_actions, nullptr, S(0));
  Td3CriticStats st;
  st.critic_loss = critic_.loss();
  st.q_mean = critic_.qSum() / (2.0 * B);
  return st;
}

template <class S>
Td3ActorStats Td3T<S>::updateActor(const BatchView<S>& b) {
  checkBatch(b);
  const int B = b.size, T = config_.threads;
  auto rows = [&](int slot) {
    int64_t r0, r1;
    util::ThreadTeam::share(B, slot, T, &r0, &r1);
    actorRows(b, static_cast<int>(r0), static_cast<int>(r1), slot);
  };
  critic_.parallel(rows);
  actor_adam_.beginStep();
  const S* grads[TwinCriticT<S>::kMaxSlots];
  for (int k = 0; k < T; ++k) grads[k] = actor_grads_[k].data();
  const double tau = config_.tau;
  auto step = [&](int slot) {
    int64_t p0, p1;
    util::ThreadTeam::share(static_cast<int64_t>(actor_params_.size()), slot, T, &p0, &p1);
    nn::AdamAlso<S> also;
    also.target = actor_target_.data();
    also.tau = tau;
    actor_adam_.applyRangeWith(actor_params_.data(), grads, T, p0, p1, also);
  };
  critic_.parallel(step);
  Td3ActorStats st;
  for (int k = 0; k < T; ++k) st.actor_loss += partial_[k].actor_loss;
  return st;
}

template <class S>
void Td3T<S>::criticTargets(const BatchView<S>& b, const S* noise, S* y) {
  checkBatch(b);
  std::copy(noise, noise + static_cast<size_t>(b.size) * act_dim_, noise_.begin());
  auto target_actions = [&](int r0, int r1) { targetActions(b, r0, r1); };
  critic_.lossRows(b, target_actions, nullptr, S(0), 0, b.size, 0);
  std::copy(critic_.y(), critic_.y() + b.size, y);
}

template <class S>
double Td3T<S>::criticLoss(const BatchView<S>& b, const S* noise, S* grad) {
  checkBatch(b);
  std::copy(noise, noise + static_cast<size_t>(b.size) * act_dim_, noise_.begin());
  auto target_actions = [&](int r0, int r1) { targetActions(b, r0, r1); };
  critic_.lossRows(b, target_actions, nullptr, S(0), 0, b.size, 0);
  const TwinCriticT<S>& twin = critic_.twin();
  if (grad) std::copy(twin.slotGrad(0), twin.slotGrad(0) + twin.totalParamCount(), grad);
  return critic_.slotLoss(0);
}

template <class S>
double Td3T<S>::actorLoss(const BatchView<S>& b, S* grad) {
  checkBatch(b);
  actorRows(b, 0, b.size, 0);
  if (grad) std::copy(actor_grads_[0].begin(), actor_grads_[0].end(), grad);
  return partial_[0].actor_loss;
}

template <class S>
void Td3T<S>::save(std::ostream& os) const {
  detail::writeAgentHeader<S>(os, "CSTD3", obs_dim_, act_dim_, config_.hidden);
  util::io::writeVector(os, actor_params_);
  util::io::writeVector(os, actor_target_);
  actor_adam_.save(os);
  critic_.save(os);
  util::io::checkStream(os, "Td3: save");
}

template <class S>
void Td3T<S>::load(std::istream& is) {
  detail::readAgentHeader<S>(is, "CSTD3", "Td3", obs_dim_, act_dim_, config_.hidden, "Td3Config.hidden");
  util::io::readArray(is, actor_params_.data(), actor_params_.size(), "Td3: actor parameters");
  util::io::readArray(is, actor_target_.data(), actor_target_.size(), "Td3: target actor parameters");
  actor_adam_.load(is);
  critic_.load(is);
}

template class Td3T<float>;
template class Td3T<double>;

}  // namespace cemsac::rl
