#include "cemsac/rl/td3.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "cemsac/util/binary_io.hpp"
#include "core_support.hpp"
#include "cemsac/util/blas.hpp"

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
  if (hidden.empty()) fail("hidden", "[]", "give at least one hidden layer size (default [256, 256])");
  for (size_t i = 0; i < hidden.size(); ++i) {
    if (hidden[i] <= 0) fail("hidden[" + std::to_string(i) + "]", std::to_string(hidden[i]), "use a size > 0");
  }
  if (!(actor_lr > 0) || !std::isfinite(actor_lr)) fail("actor_lr", numberText(actor_lr), "use a finite value > 0 (default 1e-3)");
  if (!(critic_lr > 0) || !std::isfinite(critic_lr)) fail("critic_lr", numberText(critic_lr), "use a finite value > 0 (default 1e-3)");
  if (!(gamma >= 0 && gamma <= 1)) fail("gamma", numberText(gamma), "use a value in [0, 1] (default 0.99)");
  if (!(tau > 0 && tau <= 1)) fail("tau", numberText(tau), "use a value in (0, 1] (default 0.005)");
  if (batch_size < 1) fail("batch_size", std::to_string(batch_size), "use a value >= 1 (default 100)");
  if (!(policy_noise >= 0) || !std::isfinite(policy_noise)) {
    fail("policy_noise", numberText(policy_noise), "use a finite value >= 0, a fraction of the box half-width (default 0.2)");
  }
  if (!(noise_clip >= 0) || !std::isfinite(noise_clip)) {
    fail("noise_clip", numberText(noise_clip), "use a finite value >= 0, a fraction of the box half-width (default 0.5)");
  }
  if (threads < 1 || threads > TwinCriticT<float>::kMaxSlots) {
    fail("threads", std::to_string(threads), "use 1 to " + std::to_string(TwinCriticT<float>::kMaxSlots));
  }
}

template <class S>
Td3T<S>::Td3T(int obs_dim, const ActionBox& box, const Td3Config& config, Rng& init_rng)
    : obs_dim_(obs_dim), act_dim_(box.dim()), config_(config),
      actor_(obs_dim, box, config.hidden, config.actor_activation),
      actor_params_(actor_.paramCount(), S(0)), actor_target_(actor_.paramCount(), S(0)),
      actor_grads_(checkedThreads(config), std::vector<S>(actor_.paramCount(), S(0))),
      actor_adam_(actor_.paramCount(), adamLr(config.actor_lr)),
      critic_(obs_dim, box.dim(), config.hidden, config.batch_size, config.threads, adamLr(config.critic_lr),
              config.critic_activation),
      ws_target_(actor_, config.batch_size), ws_actor_(actor_, config.batch_size) {
  const size_t B = config.batch_size, A = act_dim_, W = obs_dim + act_dim_;
  noise_.assign(B * A, S(0));
  for (int j = 0; j < act_dim_; ++j) {
    low_.push_back(static_cast<S>(box.low[j]));
    high_.push_back(static_cast<S>(box.high[j]));
    half_.push_back(static_cast<S>(box.halfWidth(j)));
  }
  xc_.assign(B * W, S(0));
  xn_.assign(B * W, S(0));
  xp_.assign(B * W, S(0));
  for (auto* v : {&q1t_, &q2t_, &y_, &q1_, &q2_, &dq1_, &dq2_}) v->assign(B, S(0));
  dact_.assign(B * A, S(0));
  partial_.resize(config.threads);
  actor_.initialize(actor_params_.data(), config.init, init_rng);
  actor_target_ = actor_params_;
  critic_.initialize(config.init, init_rng);
  blas::setThreads(1);
  if (config.threads > 1) team_ = std::make_unique<util::ThreadTeam>(config.threads);
}

template <class S>
Td3T<S>::~Td3T() = default;

template <class S>
template <class F>
void Td3T<S>::parallel(F& f) {
  if (team_) {
    team_->run(f);
  } else {
    f(0);
  }
}

template <class S>
void Td3T<S>::setActorParameters(const S* genome) {
  std::copy(genome, genome + actor_params_.size(), actor_params_.begin());
  std::copy(genome, genome + actor_target_.size(), actor_target_.begin());
}

template <class S>
void Td3T<S>::checkBatch(const BatchView<S>& b) const {
  detail::checkBatch(b, config_.batch_size, obs_dim_, act_dim_, "Td3", "Td3Config.batch_size");
}

// Rows [r0, r1): the critic inputs [s | a] and [s' | a'] with the smoothed target action
// a' = clamp(pi'(s') + clip(sigma h n, -c h, c h), low, high).
template <class S>
void Td3T<S>::targetActions(const BatchView<S>& b, int r0, int r1) {
  const int O = obs_dim_, A = act_dim_, W = O + A;
  copyRows(b.obs, O, xc_.data(), W, O, r0, r1);
  copyRows(b.act, A, xc_.data() + O, W, A, r0, r1);
  copyRows(b.next_obs, O, xn_.data(), W, O, r0, r1);
  S* an = xn_.data() + O;
  actor_.forward(actor_target_.data(), b.next_obs, O, r0, r1, ws_target_, an, W);
  const S sigma = static_cast<S>(config_.policy_noise), clip = static_cast<S>(config_.noise_clip);
  for (int r = r0; r < r1; ++r) {
    for (int j = 0; j < A; ++j) {
      const S c = clip * half_[j];
      S n = sigma * half_[j] * noise_[static_cast<size_t>(r) * A + j];
      n = n < -c ? -c : (n > c ? c : n);
      S a = an[static_cast<size_t>(r) * W + j] + n;
      a = a < low_[j] ? low_[j] : (a > high_[j] ? high_[j] : a);
      an[static_cast<size_t>(r) * W + j] = a;
    }
  }
}

template <class S>
void Td3T<S>::criticRows(const BatchView<S>& b, int r0, int r1, int slot) {
  Partial& part = partial_[slot];
  part.critic_loss = 0;
  part.q_sum = 0;
  if (r0 >= r1) {
    std::fill(critic_.slotGrad(slot), critic_.slotGrad(slot) + critic_.totalParamCount(), S(0));
    return;
  }
  targetActions(b, r0, r1);
  critic_.forward(true, xn_.data(), r0, r1, q1t_.data(), q2t_.data());
  const S gamma = static_cast<S>(config_.gamma);
  for (int r = r0; r < r1; ++r) {
    y_[r] = b.reward[r] + gamma * (S(1) - b.terminated[r]) * std::min(q1t_[r], q2t_[r]);
  }
  critic_.forward(false, xc_.data(), r0, r1, q1_.data(), q2_.data());
  const S scale = S(2) / static_cast<S>(b.size);
  double loss = 0, qs = 0;
  for (int r = r0; r < r1; ++r) {
    const S e1 = q1_[r] - y_[r], e2 = q2_[r] - y_[r];
    loss += static_cast<double>(e1) * e1 + static_cast<double>(e2) * e2;
    qs += static_cast<double>(q1_[r]) + q2_[r];
    dq1_[r] = scale * e1;
    dq2_[r] = scale * e2;
  }
  critic_.backwardParams(xc_.data(), r0, r1, dq1_.data(), dq2_.data(), slot);
  part.critic_loss = loss / b.size;
  part.q_sum = qs;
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
  critic_.forward(false, xp_.data(), r0, r1, q1_.data(), nullptr);
  // L = -mean Q1(s, pi(s))
  const S inv_b = S(1) / static_cast<S>(b.size);
  double loss = 0;
  for (int r = r0; r < r1; ++r) {
    dq1_[r] = -inv_b;
    loss -= q1_[r];
  }
  critic_.backwardActions(xp_.data(), r0, r1, dq1_.data(), nullptr, dact_.data());
  actor_.backward(actor_params_.data(), b.obs, O, r0, r1, ws_actor_, dact_.data(), A, actor_grads_[slot].data());
  part.actor_loss = loss / b.size;
}

template <class S>
Td3CriticStats Td3T<S>::updateCritic(const BatchView<S>& b, Rng& rng) {
  checkBatch(b);
  const int B = b.size, A = act_dim_, T = config_.threads;
  for (int i = 0; i < B * A; ++i) noise_[i] = static_cast<S>(rng.normal());
  const double tau = config_.tau;
  if (T == 2) {
    criticTwoThreads(b);
  } else {
    auto rows = [&](int slot) {
      int64_t r0, r1;
      util::ThreadTeam::share(B, slot, T, &r0, &r1);
      criticRows(b, static_cast<int>(r0), static_cast<int>(r1), slot);
    };
    parallel(rows);
    critic_.beginStep();
    auto step = [&](int slot) {
      int64_t p0, p1;
      util::ThreadTeam::share(static_cast<int64_t>(critic_.totalParamCount()), slot, T, &p0, &p1);
      critic_.stepRange(p0, p1, T, tau);
    };
    parallel(step);
  }
  Td3CriticStats st;
  double qs = 0;
  for (int k = 0; k < T; ++k) {
    st.critic_loss += partial_[k].critic_loss;
    qs += partial_[k].q_sum;
  }
  st.q_mean = qs / (2.0 * B);
  return st;
}

// Two threads (as SAC's): the target actor's rows are split, then thread k owns critic k (its
// target forward, its loss, gradient, Adam and Polyak range) over the whole batch.
template <class S>
void Td3T<S>::criticTwoThreads(const BatchView<S>& b) {
  const int B = b.size;
  const size_t P = critic_.paramCount();
  auto target_actor = [&](int slot) {
    int64_t r0, r1;
    util::ThreadTeam::share(B, slot, 2, &r0, &r1);
    targetActions(b, static_cast<int>(r0), static_cast<int>(r1));
  };
  team_->run(target_actor);
  auto target_critic = [&](int k) { critic_.forwardOne(k, true, xn_.data(), 0, B, k == 0 ? q1t_.data() : q2t_.data()); };
  team_->run(target_critic);
  critic_.beginStep();
  const S gamma = static_cast<S>(config_.gamma), scale = S(2) / static_cast<S>(B);
  const double tau = config_.tau;
  auto critic_step = [&](int k) {
    S* q = k == 0 ? q1_.data() : q2_.data();
    S* dq = k == 0 ? dq1_.data() : dq2_.data();
    critic_.forwardOne(k, false, xc_.data(), 0, B, q);
    double loss = 0, qs = 0;
    for (int r = 0; r < B; ++r) {
      const S y = b.reward[r] + gamma * (S(1) - b.terminated[r]) * std::min(q1t_[r], q2t_[r]);
      if (k == 0) y_[r] = y;
      const S e = q[r] - y;
      loss += static_cast<double>(e) * e;
      qs += q[r];
      dq[r] = scale * e;
    }
    critic_.backwardParamsOne(k, xc_.data(), 0, B, dq, critic_.slotGrad(0) + k * P);
    critic_.stepRange(k * P, (k + 1) * P, 1, tau);
    partial_[k].critic_loss = loss / B;
    partial_[k].q_sum = qs;
  };
  team_->run(critic_step);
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
  parallel(rows);
  actor_adam_.beginStep();
  const S* grads[TwinCriticT<S>::kMaxSlots];
  for (int k = 0; k < T; ++k) grads[k] = actor_grads_[k].data();
  const double tau = config_.tau;
  auto step = [&](int slot) {
    int64_t p0, p1;
    util::ThreadTeam::share(static_cast<int64_t>(actor_params_.size()), slot, T, &p0, &p1);
    actor_adam_.applyRange(actor_params_.data(), grads, T, p0, p1);
    polyakUpdate(actor_target_.data(), actor_params_.data(), p0, p1, tau);
  };
  parallel(step);
  Td3ActorStats st;
  for (int k = 0; k < T; ++k) st.actor_loss += partial_[k].actor_loss;
  return st;
}

template <class S>
void Td3T<S>::criticTargets(const BatchView<S>& b, const S* noise, S* y) {
  checkBatch(b);
  std::copy(noise, noise + static_cast<size_t>(b.size) * act_dim_, noise_.begin());
  criticRows(b, 0, b.size, 0);
  std::copy(y_.begin(), y_.begin() + b.size, y);
}

template <class S>
double Td3T<S>::criticLoss(const BatchView<S>& b, const S* noise, S* grad) {
  checkBatch(b);
  std::copy(noise, noise + static_cast<size_t>(b.size) * act_dim_, noise_.begin());
  criticRows(b, 0, b.size, 0);
  if (grad) std::copy(critic_.slotGrad(0), critic_.slotGrad(0) + critic_.totalParamCount(), grad);
  return partial_[0].critic_loss;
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
  io::writeHeader(os, "CSTD3", 1);
  io::writePod<uint32_t>(os, sizeof(S));
  io::writePod<int32_t>(os, obs_dim_);
  io::writePod<int32_t>(os, act_dim_);
  io::writeVector(os, config_.hidden);
  io::writeVector(os, actor_params_);
  io::writeVector(os, actor_target_);
  actor_adam_.save(os);
  critic_.save(os);
  io::checkStream(os, "Td3: save");
}

template <class S>
void Td3T<S>::load(std::istream& is) {
  io::readHeader(is, "CSTD3", 1, "Td3");
  io::readExpect<uint32_t>(is, sizeof(S), "Td3: scalar size in bytes");
  io::readExpect<int32_t>(is, obs_dim_, "Td3: obs_dim");
  io::readExpect<int32_t>(is, act_dim_, "Td3: act_dim");
  const auto hidden = io::readVector<int>(is, 64, "Td3: hidden sizes");
  if (hidden != config_.hidden) throw std::runtime_error("Td3: checkpoint hidden sizes differ from Td3Config.hidden");
  io::readArray(is, actor_params_.data(), actor_params_.size(), "Td3: actor parameters");
  io::readArray(is, actor_target_.data(), actor_target_.size(), "Td3: target actor parameters");
  actor_adam_.load(is);
  critic_.load(is);
}

template class Td3T<float>;
template class Td3T<double>;

}  // namespace cemsac::rl
