#include "cemsac/rl/sac.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "../core_support.hpp"
#include "cemsac/util/binary_io.hpp"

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
  detail::checkOffPolicyConfig(*this, fail, "paper", "256");
  if (!(alpha > 0) || !std::isfinite(alpha))
    fail("alpha", numberText(alpha), "use a finite value > 0 (paper 0.05, published code 0.2)");
  if (target_entropy && !std::isfinite(*target_entropy)) {
    fail("target_entropy", numberText(*target_entropy), "use a finite value (default -act_dim)");
  }
  if (!(alpha_lr > 0) || !std::isfinite(alpha_lr))
    fail("alpha_lr", numberText(alpha_lr), "use a finite value > 0 (default 3e-4)");
  detail::checkOffPolicyThreads(threads, fail, " (the machine's core count is a good choice)");
}

template <class S>
SacT<S>::SacT(int obs_dim, const ActionBox& box, const SacConfig& config, Rng& init_rng)
    : obs_dim_(obs_dim),
      act_dim_(box.dim()),
      config_(config),
      actor_(obs_dim, box, config.hidden),
      actor_params_(actor_.paramCount(), S(0)),
      actor_grads_(checkedThreads(config), std::vector<S>(actor_.paramCount(), S(0))),
      actor_adam_(actor_.paramCount(), adamLr(config.actor_lr)),
      critic_(obs_dim, box.dim(), config.hidden, config.batch_size, config.threads, adamLr(config.critic_lr),
              config.gamma, config.tau, nn::Activation::kRelu, config.gemm.withThreads(config.threads)),
      temperature_(config.alpha_strategy, config.alpha, config.resolvedTargetEntropy(box.dim()), config.alpha_lr),
      ws_next_(actor_, config.batch_size, config.gemm.withThreads(config.threads)),
      ws_pi_(actor_, config.batch_size, config.gemm.withThreads(config.threads)) {
  const size_t B = config.batch_size, A = act_dim_;
  eps_next_.assign(B * A, S(0));
  eps_pi_.assign(B * A, S(0));
  noise_words_.assign(4 * B * A, 0);
  for (auto* v : {&logp_next_, &logp_pi_}) v->assign(B, S(0));
  dact_.assign(B * A, S(0));
  dact2_.assign(B * A, S(0));
  partial_.resize(config.threads);
  actor_.initialize(actor_params_.data(), config.init, init_rng);
  critic_.initialize(config.init, init_rng);
}

template <class S>
SacT<S>::~SacT() = default;

template <class S>
void SacT<S>::setActorParameters(const S* genome) {
  std::copy(genome, genome + actor_params_.size(), actor_params_.begin());
}

template <class S>
void SacT<S>::checkBatch(const BatchView<S>& b) const {
  detail::checkBatch(b, config_.batch_size, obs_dim_, act_dim_, "Sac", "SacConfig.batch_size");
}

template <class S>
void SacT<S>::targetActions(const BatchView<S>& b, int r0, int r1) {
  const int O = obs_dim_, W = critic_.width();
  actor_.sample(actor_params_.data(), b.next_obs, O, r0, r1, eps_next_.data(), ws_next_, critic_.targetInput() + O, W,
                logp_next_.data());
}

// Actor loss and gradient for rows [r0, r1), into slot `slot` (critics already stepped). The
// critic input [s | a~] reuses the critic step's [s | a] buffer: its s columns hold these rows
// already when obs_ready (update() after the critic step), and the stored actions are no longer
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
  S* xc = critic_.input();
  S *q1 = critic_.q1(), *q2 = critic_.q2(), *dq1 = critic_.dq1(), *dq2 = critic_.dq2();
  if (!obs_ready) copyRows(b.obs, O, xc, W, O, r0, r1);
  actor_.sample(actor_params_.data(), b.obs, O, r0, r1, eps_pi_.data(), ws_pi_, xc + O, W, logp_pi_.data());
  critic_.twin().forward(false, xc, r0, r1, q1, q2);
  // L_pi = mean (alpha log pi - min(Q1, Q2)); the min's gradient goes to the smaller critic.
  // One loop, not Eigen: the loss and the log-prob sum (which automatic alpha reads) are summed in
  // double in row order, and an Eigen reduction would change that order and so the run's bits.
  const S inv_b = S(1) / static_cast<S>(b.size);
  double loss = 0, lsum = 0;
  for (int r = r0; r < r1; ++r) {
    const bool use1 = q1[r] <= q2[r];
    const S qmin = use1 ? q1[r] : q2[r];
    dq1[r] = use1 ? -inv_b : S(0);
    dq2[r] = use1 ? S(0) : -inv_b;
    loss += static_cast<double>(alpha * logp_pi_[r] - qmin);
    lsum += logp_pi_[r];
  }
  critic_.twin().backwardActions(xc, r0, r1, dq1, dq2, dact_.data());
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
  // all noise first, in a fixed order (independent of the thread count): eps' then eps, as
  // rng.normal() would draw them, but only the words here; the threads turn their own rows'
  // words into normals where they use them (log, sqrt and cos are most of a draw's cost, and
  // serial work here is time the second thread waits)
  const size_t words = static_cast<size_t>(4) * B * A;
  for (size_t i = 0; i < words; ++i) noise_words_[i] = rng.nextU64();
  const uint64_t* words_pi = noise_words_.data() + words / 2;
  const S alpha = static_cast<S>(temperature_.alpha());

  // 1. the critic step (loss, gradients, Adam and Polyak), a' ~ pi(.|s') as its target actions
  auto target_actions = [&](int r0, int r1) {
    noiseRows(eps_next_.data(), noise_words_.data(), r0, r1);
    targetActions(b, r0, r1);
  };
  critic_.update(b, target_actions, logp_next_.data(), alpha);
  // 2. actor loss and gradients with the updated critics
  if (T == 2) {
    actorTwoThreads(b, alpha, words_pi);
  } else {
    auto actor_rows = [&](int slot) {
      int64_t r0, r1;
      util::ThreadTeam::share(B, slot, T, &r0, &r1);
      noiseRows(eps_pi_.data(), words_pi, static_cast<int>(r0), static_cast<int>(r1));
      actorRows(b, alpha, static_cast<int>(r0), static_cast<int>(r1), slot, true);
    };
    critic_.parallel(actor_rows);
  }
  actor_adam_.beginStep();
  const S* grads[TwinCriticT<S>::kMaxSlots];
  for (int k = 0; k < T; ++k) grads[k] = actor_grads_[k].data();
  auto actor_step = [&](int slot) {
    int64_t p0, p1;
    util::ThreadTeam::share(static_cast<int64_t>(actor_params_.size()), slot, T, &p0, &p1);
    actor_adam_.applyRange(actor_params_.data(), grads, T, p0, p1);
  };
  critic_.parallel(actor_step);

  // statistics (summed in slot order) and 3. the alpha step
  SacUpdateStats st;
  double q_sum = critic_.qSum(), logp_sum = 0;
  st.critic_loss = critic_.loss();
  for (int k = 0; k < T; ++k) {
    st.actor_loss += partial_[k].actor_loss;
    logp_sum += partial_[k].logp_sum;
  }
  const double mean_logp = logp_sum / B;
  st.q_mean = q_sum / (2.0 * B);
  st.entropy = -mean_logp;
  st.alpha_loss = temperature_.update(mean_logp);
  st.alpha = temperature_.alpha();
  return st;
}

// Two threads, after the critic step (CriticEnsembleT: thread k owns critic k): the actor's
// work is split by rows, the critics' passes by critic (each core reads one critic's weights).
template <class S>
void SacT<S>::noiseRows(S* eps, const uint64_t* words, int r0, int r1) const {
  const size_t A = static_cast<size_t>(act_dim_);
  for (size_t i = static_cast<size_t>(r0) * A; i < static_cast<size_t>(r1) * A; ++i) {
    eps[i] = static_cast<S>(Rng::normalFromWords(words[2 * i], words[2 * i + 1]));
  }
}

template <class S>
void SacT<S>::actorTwoThreads(const BatchView<S>& b, S alpha, const uint64_t* words_pi) {
  const int B = b.size, O = obs_dim_, A = act_dim_, W = O + A;
  S* xc = critic_.input();
  S *q1 = critic_.q1(), *q2 = critic_.q2();
  TwinCriticT<S>& twin = critic_.twin();
  // rows: a~ ~ pi(.|s) into the action columns of [s | a]
  auto pi_actor = [&](int slot) {
    int64_t r0, r1;
    util::ThreadTeam::share(B, slot, 2, &r0, &r1);
    noiseRows(eps_pi_.data(), words_pi, static_cast<int>(r0), static_cast<int>(r1));
    actor_.sample(actor_params_.data(), b.obs, O, r0, r1, eps_pi_.data(), ws_pi_, xc + O, W, logp_pi_.data());
  };
  critic_.parallel(pi_actor);
  // critic k: Q_k(s, a~)
  auto pi_critic = [&](int k) { twin.forwardOne(k, false, xc, 0, B, k == 0 ? q1 : q2); };
  critic_.parallel(pi_critic);
  // critic k: dL/da through Q_k where it is the minimum
  const S inv_b = S(1) / static_cast<S>(B);
  auto pi_critic_back = [&](int k) {
    S* dq = k == 0 ? critic_.dq1() : critic_.dq2();
    for (int r = 0; r < B; ++r) {
      const bool use1 = q1[r] <= q2[r];
      dq[r] = (use1 == (k == 0)) ? -inv_b : S(0);
    }
    twin.backwardActionsOne(k, xc, 0, B, dq, k == 0 ? dact_.data() : dact2_.data());
  };
  critic_.parallel(pi_critic_back);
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
      const S qmin = q1[r] <= q2[r] ? q1[r] : q2[r];
      loss += static_cast<double>(alpha * logp_pi_[r] - qmin);
      lsum += logp_pi_[r];
    }
    for (int64_t i = r0 * A; i < r1 * A; ++i) dact_[i] += dact2_[i];
    actor_.backward(actor_params_.data(), b.obs, O, static_cast<int>(r0), static_cast<int>(r1), ws_pi_, dact_.data(), A,
                    alpha * inv_b, actor_grads_[slot].data());
    partial_[slot].actor_loss = loss / B;
    partial_[slot].logp_sum = lsum;
  };
  critic_.parallel(actor_back);
}

template <class S>
void SacT<S>::criticTargets(const BatchView<S>& b, const S* eps_next, S* y) {
  checkBatch(b);
  std::copy(eps_next, eps_next + static_cast<size_t>(b.size) * act_dim_, eps_next_.begin());
  auto target_actions = [&](int r0, int r1) { targetActions(b, r0, r1); };
  critic_.lossRows(b, target_actions, logp_next_.data(), static_cast<S>(temperature_.alpha()), 0, b.size, 0);
  std::copy(critic_.y(), critic_.y() + b.size, y);
}

template <class S>
double SacT<S>::criticLoss(const BatchView<S>& b, const S* eps_next, S* grad) {
  checkBatch(b);
  std::copy(eps_next, eps_next + static_cast<size_t>(b.size) * act_dim_, eps_next_.begin());
  auto target_actions = [&](int r0, int r1) { targetActions(b, r0, r1); };
  critic_.lossRows(b, target_actions, logp_next_.data(), static_cast<S>(temperature_.alpha()), 0, b.size, 0);
  const TwinCriticT<S>& twin = critic_.twin();
  if (grad) std::copy(twin.slotGrad(0), twin.slotGrad(0) + twin.totalParamCount(), grad);
  return critic_.slotLoss(0);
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
  detail::writeAgentHeader<S>(os, "CSSAC", obs_dim_, act_dim_, config_.hidden);
  util::io::writeVector(os, actor_params_);
  actor_adam_.save(os);
  critic_.save(os);
  temperature_.save(os);
  util::io::checkStream(os, "Sac: save");
}

template <class S>
void SacT<S>::load(std::istream& is) {
  detail::readAgentHeader<S>(is, "CSSAC", "Sac", obs_dim_, act_dim_, config_.hidden, "SacConfig.hidden");
  util::io::readArray(is, actor_params_.data(), actor_params_.size(), "Sac: actor parameters");
  actor_adam_.load(is);
  critic_.load(is);
  temperature_.load(is);
}

template class SacT<float>;
template class SacT<double>;

}  // namespace cemsac::rl
