#include "cemsac/rl/critic_ensemble.hpp"

#include <algorithm>

#include <Eigen/Core>

#include "../core_support.hpp"

namespace cemsac::rl {

namespace {

// A column of `n` values of a flat buffer, as an Eigen array (no copy).
template <class S>
using Column = Eigen::Map<Eigen::Array<S, Eigen::Dynamic, 1>>;
template <class S>
using ConstColumn = Eigen::Map<const Eigen::Array<S, Eigen::Dynamic, 1>>;

}  // namespace

template <class S>
CriticEnsembleT<S>::CriticEnsembleT(int obs_dim, int act_dim, const std::vector<int>& hidden, int max_rows, int threads,
                                    const nn::AdamConfig& adam, double gamma, double tau, nn::Activation activation,
                                    const nn::GemmConfig& gemm)
    : threads_(threads),
      gamma_(gamma),
      tau_(tau),
      twin_(obs_dim, act_dim, hidden, max_rows, threads, adam, activation, gemm) {
  const size_t B = max_rows, W = obs_dim + act_dim;
  xc_.assign(B * W, S(0));
  xn_.assign(B * W, S(0));
  for (auto* v : {&q1t_, &q2t_, &y_, &y2_, &q1_, &q2_, &dq1_, &dq2_}) v->assign(B, S(0));
  partial_.resize(threads);
  if (threads > 1) team_ = std::make_unique<util::ThreadTeam>(threads);
}

template <class S>
CriticEnsembleT<S>::~CriticEnsembleT() = default;

template <class S>
void CriticEnsembleT<S>::copyInputs(const BatchView<S>& b, int r0, int r1) {
  const int O = twin_.obsDim(), A = twin_.actDim(), W = O + A;
  detail::copyRows(b.obs, O, xc_.data(), W, O, r0, r1);
  detail::copyRows(b.act, A, xc_.data() + O, W, A, r0, r1);
  detail::copyRows(b.next_obs, O, xn_.data(), W, O, r0, r1);
}

template <class S>
void CriticEnsembleT<S>::targets(const BatchView<S>& b, const S* logp_next, S alpha, int r0, int r1, S* y) const {
  const int n = r1 - r0;
  const ConstColumn<S> reward(b.reward + r0, n), terminated(b.terminated + r0, n);
  const ConstColumn<S> q1t(q1t_.data() + r0, n), q2t(q2t_.data() + r0, n);
  Column<S> out(y + r0, n);
  const S gamma = static_cast<S>(gamma_);
  // the same operations in the same order as the scalar formula (cwiseMin is std::min)
  if (logp_next) {
    const ConstColumn<S> logp(logp_next + r0, n);
    out = reward + gamma * (S(1) - terminated) * (q1t.min(q2t) - alpha * logp);
  } else {
    out = reward + gamma * (S(1) - terminated) * q1t.min(q2t);
  }
}

template <class S>
void CriticEnsembleT<S>::lossAfterTargets(const BatchView<S>& b, const S* logp_next, S alpha, int r0, int r1,
                                          int slot) {
  const int n = r1 - r0;
  twin_.forward(true, xn_.data(), r0, r1, q1t_.data(), q2t_.data());
  targets(b, logp_next, alpha, r0, r1, y_.data());
  twin_.forward(false, xc_.data(), r0, r1, q1_.data(), q2_.data());
  // L_Q = mean (Q1 - y)^2 + mean (Q2 - y)^2, dL/dQi = 2 (Qi - y) / B
  const S scale = S(2) / static_cast<S>(b.size);
  const ConstColumn<S> y(y_.data() + r0, n), q1(q1_.data() + r0, n), q2(q2_.data() + r0, n);
  Column<S>(dq1_.data() + r0, n) = scale * (q1 - y);
  Column<S>(dq2_.data() + r0, n) = scale * (q2 - y);
  double loss = 0, qs = 0;
  for (int r = r0; r < r1; ++r) {
    const S e1 = q1_[r] - y_[r], e2 = q2_[r] - y_[r];
    loss += static_cast<double>(e1) * e1 + static_cast<double>(e2) * e2;
    qs += static_cast<double>(q1_[r]) + q2_[r];
  }
  twin_.backwardParams(xc_.data(), r0, r1, dq1_.data(), dq2_.data(), slot);
  partial_[slot].loss = loss / b.size;
  partial_[slot].q_sum = qs;
}

template <class S>
void CriticEnsembleT<S>::updateTwoThreads(const BatchView<S>& b, const S* logp_next, S alpha) {
  const int B = b.size;
  const size_t P = twin_.paramCount();
  // critic k: Q'_k(s', a')
  auto target_critic = [&](int k) { twin_.forwardOne(k, true, xn_.data(), 0, B, k == 0 ? q1t_.data() : q2t_.data()); };
  team_->run(target_critic);
  // critic k: y (each thread its own copy), its loss and gradient, its Adam step and Polyak
  twin_.beginStep();
  const S scale = S(2) / static_cast<S>(B);
  auto critic_step = [&](int k) {
    S* q = k == 0 ? q1_.data() : q2_.data();
    S* dq = k == 0 ? dq1_.data() : dq2_.data();
    S* y = k == 0 ? y_.data() : y2_.data();
    twin_.forwardOne(k, false, xc_.data(), 0, B, q);
    targets(b, logp_next, alpha, 0, B, y);
    const ConstColumn<S> yk(y, B), qk(q, B);
    Column<S>(dq, B) = scale * (qk - yk);
    double loss = 0, qs = 0;
    for (int r = 0; r < B; ++r) {
      const S e = q[r] - y[r];
      loss += static_cast<double>(e) * e;
      qs += q[r];
    }
    twin_.backwardParamsOne(k, xc_.data(), 0, B, dq, twin_.slotGrad(0) + k * P);
    twin_.stepRange(k * P, (k + 1) * P, 1, tau_);
    partial_[k].loss = loss / B;
    partial_[k].q_sum = qs;
  };
  team_->run(critic_step);
}

template <class S>
void CriticEnsembleT<S>::stepSlots() {
  const int T = threads_;
  twin_.beginStep();
  auto step = [&](int slot) {
    int64_t p0, p1;
    util::ThreadTeam::share(static_cast<int64_t>(twin_.totalParamCount()), slot, T, &p0, &p1);
    twin_.stepRange(p0, p1, T, tau_);
  };
  parallel(step);
}

template <class S>
double CriticEnsembleT<S>::loss() const {
  double s = 0;
  for (int k = 0; k < threads_; ++k) s += partial_[k].loss;
  return s;
}

template <class S>
double CriticEnsembleT<S>::qSum() const {
  double s = 0;
  for (int k = 0; k < threads_; ++k) s += partial_[k].q_sum;
  return s;
}

template class CriticEnsembleT<float>;
template class CriticEnsembleT<double>;

}  // namespace cemsac::rl
