#include "cemsac/rl/sac.hpp"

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
  throw std::invalid_argument("SacConfig." + field + " = " + value + " is invalid; " + allowed);
}

nn::AdamConfig adamLr(double lr) {
  nn::AdamConfig c;
  c.lr = lr;
  return c;
}

int checkedThreads(const SacConfig& c) {
  c.validate();
  return c.threads;
}

using detail::copyRows;

}  // namespace

void SacConfig::validate() const {
  if (hidden.empty()) fail("hidden", "[]", "give at least one hidden layer size (default [256, 256])");
  for (size_t i = 0; i < hidden.size(); ++i) {
    if (hidden[i] <= 0) fail("hidden[" + std::to_string(i) + "]", std::to_string(hidden[i]), "use a size > 0");
  }
  if (!(actor_lr > 0) || !std::isfinite(actor_lr)) fail("actor_lr", numberText(actor_lr), "use a finite value > 0 (paper 1e-3)");
  if (!(critic_lr > 0) || !std::isfinite(critic_lr)) fail("critic_lr", numberText(critic_lr), "use a finite value > 0 (paper 1e-3)");
  if (!(gamma >= 0 && gamma <= 1)) fail("gamma", numberText(gamma), "use a value in [0, 1] (paper 0.99)");
  if (!(tau > 0 && tau <= 1)) fail("tau", numberText(tau), "use a value in (0, 1] (paper 0.005)");
  if (batch_size < 1) fail("batch_size", std::to_string(batch_size), "use a value >= 1 (paper 256)");
  if (!(alpha > 0) || !std::isfinite(alpha)) fail("alpha", numberText(alpha), "use a finite value > 0 (paper 0.05, published code 0.2)");
  if (target_entropy && !std::isfinite(*target_entropy)) {
    fail("target_entropy", numberText(*target_entropy), "use a finite value (default -act_dim)");
  }
  if (!(alpha_lr > 0) || !std::isfinite(alpha_lr)) fail("alpha_lr", numberText(alpha_lr), "use a finite value > 0 (default 3e-4)");
  if (threads < 1 || threads > TwinCriticT<float>::kMaxSlots) {
    fail("threads", std::to_string(threads), "use 1 to " + std::to_string(TwinCriticT<float>::kMaxSlots) +
                                                 " (the machine's core count is a good choice)");
  }
}

template <class S>
SacT<S>::SacT(int obs_dim, const ActionBox& box, const SacConfig& config, Rng& init_rng)
    : obs_dim_(obs_dim), act_dim_(box.dim()), config_(config),
      actor_(obs_dim, box, config.hidden),
      actor_params_(actor_.paramCount(), S(0)),
      actor_grads_(checkedThreads(config), std::vector<S>(actor_.paramCount(), S(0))),
      actor_adam_(actor_.paramCount(), adamLr(config.actor_lr)),
      critic_(obs_dim, box.dim(), config.hidden, config.batch_size, config.threads, adamLr(config.critic_lr)),
      temperature_(config.alpha_strategy, config.alpha, config.resolvedTargetEntropy(box.dim()), config.alpha_lr),
      ws_next_(actor_, config.batch_size), ws_pi_(actor_, config.batch_size) {
  const size_t B = config.batch_size, A = act_dim_, W = obs_dim + act_dim_;
  eps_next_.assign(B * A, S(0));
  eps_pi_.assign(B * A, S(0));
  xc_.assign(B * W, S(0));
  xn_.assign(B * W, S(0));
  for (auto* v : {&logp_next_, &logp_pi_, &q1t_, &q2t_, &y_, &q1_, &q2_, &dq1_, &dq2_}) v->assign(B, S(0));
  dact_.assign(B * A, S(0));
  dact2_.assign(B * A, S(0));
  partial_.resize(config.threads);
  actor_.initialize(actor_params_.data(), config.init, init_rng);
  critic_.initialize(config.init, init_rng);
  // our threads split the batch; a second (OpenBLAS) pool would spin against them
  blas::setThreads(1);
  if (config.threads > 1) team_ = std::make_unique<util::ThreadTeam>(config.threads);
}

template <class S>
SacT<S>::~SacT() = default;

template <class S>
template <class F>
void SacT<S>::parallel(F& f) {
  if (team_) {
    team_->run(f);
  } else {
    f(0);
  }
}

template <class S>
void SacT<S>::setActorParameters(const S* genome) {
  std::copy(genome, genome + actor_params_.size(), actor_params_.begin());
}

template <class S>
void SacT<S>::checkBatch(const BatchView<S>& b) const {
  detail::checkBatch(b, config_.batch_size, obs_dim_, act_dim_, "Sac", "SacConfig.batch_size");
}

// Critic loss and gradient for rows [r0, r1), into slot `slot`.
template <class S>
void SacT<S>::criticRows(const BatchView<S>& b, S alpha, int r0, int r1, int slot) {
  const int O = obs_dim_, A = act_dim_, W = O + A;
  Partial& part = partial_[slot];
  part.critic_loss = 0;
  part.q_sum = 0;
  if (r0 >= r1) {
    // an empty share (batch smaller than the team) contributes a zero gradient
    std::fill(critic_.slotGrad(slot), critic_.slotGrad(slot) + critic_.totalParamCount(), S(0));
    return;
  }
  // critic inputs [s | a] and [s' | .] (the actor writes a' into the action columns)
  copyRows(b.obs, O, xc_.data(), W, O, r0, r1);
  copyRows(b.act, A, xc_.data() + O, W, A, r0, r1);
  copyRows(b.next_obs, O, xn_.data(), W, O, r0, r1);
  // target: a' ~ pi(.|s'), y = r + gamma (1 - terminated) (min Q'(s', a') - alpha log pi(a'|s'))
  actor_.sample(actor_params_.data(), b.next_obs, O, r0, r1, eps_next_.data(), ws_next_, xn_.data() + O, W,
                logp_next_.data());
  critic_.forward(true, xn_.data(), r0, r1, q1t_.data(), q2t_.data());
  const S gamma = static_cast<S>(config_.gamma);
  for (int r = r0; r < r1; ++r) {
    const S qmin = std::min(q1t_[r], q2t_[r]);
    y_[r] = b.reward[r] + gamma * (S(1) - b.terminated[r]) * (qmin - alpha * logp_next_[r]);
  }
  // L_Q = mean (Q1 - y)^2 + mean (Q2 - y)^2, dL/dQi = 2 (Qi - y) / B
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

// Actor loss and gradient for rows [r0, r1), into slot `slot` (critics already stepped). The
// critic input [s | a~] reuses the critic step's [s | a] buffer: its s columns hold these rows
// already when obs_ready (update() after criticRows), and the stored actions are no longer
// needed once the critic step's weight gradient has been formed.
template <class S>
void SacT<S>::actorRows(const BatchView<S>& b, S alpha, int r0, int r1, int slot, bool obs_ready) {
  const int O = obs_dim_, A = act_dim_, W = O + A;
  Partial& part = partial_[slot];
  part.actor_loss = 0;
  part.logp_sum = 0;
  if (r0 >= r1) {
    std::fill(actor_grads_[slot].begin(), actor_grads_[slot].end(), S(0));
    return;
  }
  if (!obs_ready) copyRows(b.obs, O, xc_.data(), W, O, r0, r1);
  actor_.sample(actor_params_.data(), b.obs, O, r0, r1, eps_pi_.data(), ws_pi_, xc_.data() + O, W, logp_pi_.data());
  critic_.forward(false, xc_.data(), r0, r1, q1_.data(), q2_.data());
  // L_pi = mean (alpha log pi - min(Q1, Q2)); the min's gradient goes to the smaller critic
  const S inv_b = S(1) / static_cast<S>(b.size);
  double loss = 0, lsum = 0;
  for (int r = r0; r < r1; ++r) {
    const bool use1 = q1_[r] <= q2_[r];
    const S qmin = use1 ? q1_[r] : q2_[r];
    dq1_[r] = use1 ? -inv_b : S(0);
    dq2_[r] = use1 ? S(0) : -inv_b;
    loss += static_cast<double>(alpha * logp_pi_[r] - qmin);
    lsum += logp_pi_[r];
  }
  critic_.backwardActions(xc_.data(), r0, r1, dq1_.data(), dq2_.data(), dact_.data());
  actor_.backward(actor_params_.data(), b.obs, O, r0, r1, ws_pi_, dact_.data(), A, alpha * inv_b,
                  actor_grads_[slot].data());
  part.actor_loss = loss / b.size;
  part.logp_sum = lsum;
}

template <class S>
SacUpdateStats SacT<S>::update(const BatchView<S>& b, Rng& rng) {
  checkBatch(b);
  const int B = b.size, A = act_dim_;
  const int T = config_.threads;
  // all noise first, in a fixed order (independent of the thread count)
  for (int i = 0; i < B * A; ++i) eps_next_[i] = static_cast<S>(rng.normal());
  for (int i = 0; i < B * A; ++i) eps_pi_[i] = static_cast<S>(rng.normal());
  const S alpha = static_cast<S>(temperature_.alpha());
  const double tau = config_.tau;

  if (T == 2) {
    updateTwoThreads(b, alpha);
  } else {
    // 1. critic loss and gradients, rows split over the team
    auto critic_rows = [&](int slot) {
      int64_t r0, r1;
      util::ThreadTeam::share(B, slot, T, &r0, &r1);
      criticRows(b, alpha, static_cast<int>(r0), static_cast<int>(r1), slot);
    };
    parallel(critic_rows);
    // critic Adam (summing the slots) + Polyak, parameter range split over the team
    critic_.beginStep();
    auto critic_step = [&](int slot) {
      int64_t p0, p1;
      util::ThreadTeam::share(static_cast<int64_t>(critic_.totalParamCount()), slot, T, &p0, &p1);
      critic_.stepRange(p0, p1, T, tau);
    };
    parallel(critic_step);
    // 2. actor loss and gradients with the updated critics
    auto actor_rows = [&](int slot) {
      int64_t r0, r1;
      util::ThreadTeam::share(B, slot, T, &r0, &r1);
      actorRows(b, alpha, static_cast<int>(r0), static_cast<int>(r1), slot, true);
    };
    parallel(actor_rows);
  }
  actor_adam_.beginStep();
  const S* grads[TwinCriticT<S>::kMaxSlots];
  for (int k = 0; k < T; ++k) grads[k] = actor_grads_[k].data();
  auto actor_step = [&](int slot) {
    int64_t p0, p1;
    util::ThreadTeam::share(static_cast<int64_t>(actor_params_.size()), slot, T, &p0, &p1);
    actor_adam_.applyRange(actor_params_.data(), grads, T, p0, p1);
  };
  parallel(actor_step);

  // statistics (summed in slot order) and 3. the alpha step
  SacUpdateStats st;
  double q_sum = 0, logp_sum = 0;
  for (int k = 0; k < T; ++k) {
    st.critic_loss += partial_[k].critic_loss;
    st.actor_loss += partial_[k].actor_loss;
    q_sum += partial_[k].q_sum;
    logp_sum += partial_[k].logp_sum;
  }
  const double mean_logp = logp_sum / B;
  st.q_mean = q_sum / (2.0 * B);
  st.entropy = -mean_logp;
  st.alpha_loss = temperature_.update(mean_logp);
  st.alpha = temperature_.alpha();
  return st;
}

// Two threads: the actor's work is split by rows, the critics' work by critic (thread k owns
// Q_{k+1}: its forward and backward passes over the whole batch, its gradient, its Adam and
// Polyak range). Critic GEMMs keep all batch rows and each core reads one critic's weights,
// and the critics need no gradient reduction. The arithmetic per critic is that of one thread.
template <class S>
void SacT<S>::updateTwoThreads(const BatchView<S>& b, S alpha) {
  const int B = b.size, O = obs_dim_, A = act_dim_, W = O + A;
  const size_t P = critic_.paramCount();
  const S gamma = static_cast<S>(config_.gamma);
  const S scale = S(2) / static_cast<S>(B);
  const double tau = config_.tau;
  // rows: critic inputs and a' ~ pi(.|s')
  auto target_actor = [&](int slot) {
    int64_t r0, r1;
    util::ThreadTeam::share(B, slot, 2, &r0, &r1);
    copyRows(b.obs, O, xc_.data(), W, O, r0, r1);
    copyRows(b.act, A, xc_.data() + O, W, A, r0, r1);
    copyRows(b.next_obs, O, xn_.data(), W, O, r0, r1);
    actor_.sample(actor_params_.data(), b.next_obs, O, r0, r1, eps_next_.data(), ws_next_, xn_.data() + O, W,
                  logp_next_.data());
  };
  team_->run(target_actor);
  // critic k: Q'_k(s', a')
  auto target_critic = [&](int k) { critic_.forwardOne(k, true, xn_.data(), 0, B, k == 0 ? q1t_.data() : q2t_.data()); };
  team_->run(target_critic);
  // critic k: y, its loss and gradient, its Adam step and Polyak
  critic_.beginStep();
  auto critic_step = [&](int k) {
    S* q = k == 0 ? q1_.data() : q2_.data();
    S* dq = k == 0 ? dq1_.data() : dq2_.data();
    critic_.forwardOne(k, false, xc_.data(), 0, B, q);
    double loss = 0, qs = 0;
    for (int r = 0; r < B; ++r) {
      const S qmin = std::min(q1t_[r], q2t_[r]);
      const S y = b.reward[r] + gamma * (S(1) - b.terminated[r]) * (qmin - alpha * logp_next_[r]);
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
  // rows: a~ ~ pi(.|s) into the action columns of [s | a]
  auto pi_actor = [&](int slot) {
    int64_t r0, r1;
    util::ThreadTeam::share(B, slot, 2, &r0, &r1);
    actor_.sample(actor_params_.data(), b.obs, O, r0, r1, eps_pi_.data(), ws_pi_, xc_.data() + O, W, logp_pi_.data());
  };
  team_->run(pi_actor);
  // critic k: Q_k(s, a~)
  auto pi_critic = [&](int k) { critic_.forwardOne(k, false, xc_.data(), 0, B, k == 0 ? q1_.data() : q2_.data()); };
  team_->run(pi_critic);
  // critic k: dL/da through Q_k where it is the minimum
  const S inv_b = S(1) / static_cast<S>(B);
  auto pi_critic_back = [&](int k) {
    S* dq = k == 0 ? dq1_.data() : dq2_.data();
    for (int r = 0; r < B; ++r) {
      const bool use1 = q1_[r] <= q2_[r];
      dq[r] = (use1 == (k == 0)) ? -inv_b : S(0);
    }
    critic_.backwardActionsOne(k, xc_.data(), 0, B, dq, k == 0 ? dact_.data() : dact2_.data());
  };
  team_->run(pi_critic_back);
  // rows: the actor's loss and gradient
  auto actor_back = [&](int slot) {
    int64_t r0, r1;
    util::ThreadTeam::share(B, slot, 2, &r0, &r1);
    partial_[slot].actor_loss = 0;
    partial_[slot].logp_sum = 0;
    if (r0 >= r1) {
      std::fill(actor_grads_[slot].begin(), actor_grads_[slot].end(), S(0));
      return;
    }
    double loss = 0, lsum = 0;
    for (int64_t r = r0; r < r1; ++r) {
      const S qmin = q1_[r] <= q2_[r] ? q1_[r] : q2_[r];
      loss += static_cast<double>(alpha * logp_pi_[r] - qmin);
      lsum += logp_pi_[r];
    }
    for (int64_t i = r0 * A; i < r1 * A; ++i) dact_[i] += dact2_[i];
    actor_.backward(actor_params_.data(), b.obs, O, static_cast<int>(r0), static_cast<int>(r1), ws_pi_, dact_.data(), A,
                    alpha * inv_b, actor_grads_[slot].data());
    partial_[slot].actor_loss = loss / B;
    partial_[slot].logp_sum = lsum;
  };
  team_->run(actor_back);
}

template <class S>
void SacT<S>::criticTargets(const BatchView<S>& b, const S* eps_next, S* y) {
  checkBatch(b);
  std::copy(eps_next, eps_next + static_cast<size_t>(b.size) * act_dim_, eps_next_.begin());
  criticRows(b, static_cast<S>(temperature_.alpha()), 0, b.size, 0);
  std::copy(y_.begin(), y_.begin() + b.size, y);
}

template <class S>
double SacT<S>::criticLoss(const BatchView<S>& b, const S* eps_next, S* grad) {
  checkBatch(b);
  std::copy(eps_next, eps_next + static_cast<size_t>(b.size) * act_dim_, eps_next_.begin());
  criticRows(b, static_cast<S>(temperature_.alpha()), 0, b.size, 0);
  if (grad) std::copy(critic_.slotGrad(0), critic_.slotGrad(0) + critic_.totalParamCount(), grad);
  return partial_[0].critic_loss;
}

template <class S>
double SacT<S>::actorLoss(const BatchView<S>& b, const S* eps, S* grad, double* mean_logp) {
  checkBatch(b);
  std::copy(eps, eps + static_cast<size_t>(b.size) * act_dim_, eps_pi_.begin());
  actorRows(b, static_cast<S>(temperature_.alpha()), 0, b.size, 0, false);
  if (grad) std::copy(actor_grads_[0].begin(), actor_grads_[0].end(), grad);
  if (mean_logp) *mean_logp = partial_[0].logp_sum / b.size;
  return partial_[0].actor_loss;
}

template <class S>
void SacT<S>::save(std::ostream& os) const {
  io::writeHeader(os, "CSSAC", 1);
  io::writePod<uint32_t>(os, sizeof(S));
  io::writePod<int32_t>(os, obs_dim_);
  io::writePod<int32_t>(os, act_dim_);
  io::writeVector(os, config_.hidden);
  io::writeVector(os, actor_params_);
  actor_adam_.save(os);
  critic_.save(os);
  temperature_.save(os);
  io::checkStream(os, "Sac: save");
}

template <class S>
void SacT<S>::load(std::istream& is) {
  io::readHeader(is, "CSSAC", 1, "Sac");
  io::readExpect<uint32_t>(is, sizeof(S), "Sac: scalar size in bytes");
  io::readExpect<int32_t>(is, obs_dim_, "Sac: obs_dim");
  io::readExpect<int32_t>(is, act_dim_, "Sac: act_dim");
  const auto hidden = io::readVector<int>(is, 64, "Sac: hidden sizes");
  if (hidden != config_.hidden) throw std::runtime_error("Sac: checkpoint hidden sizes differ from SacConfig.hidden");
  io::readArray(is, actor_params_.data(), actor_params_.size(), "Sac: actor parameters");
  actor_adam_.load(is);
  critic_.load(is);
  temperature_.load(is);
}

template class SacT<float>;
template class SacT<double>;

}  // namespace cemsac::rl
