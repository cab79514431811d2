#include "cemsac/rl/gaussian_actor.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>

namespace cemsac::rl {

namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;  // log(2 pi) / 2
int validatedDim(const ActionBox& box) {
  box.validate();
  return box.dim();
}
// float rounding of centre + h * tanh can land a hair outside a box such as +-0.4
double clampToBox(double a, double lo, double hi) { return a < lo ? lo : (a > hi ? hi : a); }
}  // namespace

template <class S>
GaussianActorT<S>::GaussianActorT(int obs_dim, const ActionBox& box, const std::vector<int>& hidden)
    : net_(obs_dim, hidden, 2 * validatedDim(box)), box_(box), act_dim_(box.dim()) {
  for (int j = 0; j < act_dim_; ++j) {
    centre_.push_back(static_cast<S>(box.centre(j)));
    half_.push_back(static_cast<S>(box.halfWidth(j)));
  }
}

template <class S>
void GaussianActorT<S>::initialize(S* params, nn::Init init, Rng& rng) const {
  net_.initialize(params, init, rng);
}

template <class S>
void GaussianActorT<S>::sample(const S* params, const S* obs, int ld_obs, int r0, int r1, const S* eps,
                               GaussianActorWorkspace<S>& ws, S* act, int ld_act, S* logp) const {
  assert(r1 <= ws.maxRows());
  net_.forward(params, obs, ld_obs, r0, r1, ws.mlp);
  const int A = act_dim_;
  const S* head = ws.mlp.output();
  const S lo = static_cast<S>(kLogStdMin), hi = static_cast<S>(kLogStdMax);
  const S half_log_2pi = static_cast<S>(kHalfLog2Pi), sq_eps = static_cast<S>(kSquashEpsilon);
  for (int r = r0; r < r1; ++r) {
    const S* mu = head + static_cast<size_t>(r) * 2 * A;
    const S* l = mu + A;
    const size_t o = static_cast<size_t>(r) * A;
    S lp = 0;
    for (int j = 0; j < A; ++j) {
      // the clamp keeps a NaN (comparisons are false), so divergence stays visible
      const S ls = l[j] < lo ? lo : (l[j] > hi ? hi : l[j]);
      const S sd = std::exp(ls);
      const S e = eps[o + j];
      const S t = std::tanh(mu[j] + sd * e);
      ws.tanh_u[o + j] = t;
      ws.std_dev[o + j] = sd;
      ws.eps[o + j] = e;
      ws.inside[o + j] = (l[j] >= lo && l[j] <= hi) ? S(1) : S(0);
      act[static_cast<size_t>(r) * ld_act + j] = centre_[j] + half_[j] * t;
      lp += -S(0.5) * e * e - ls - half_log_2pi - std::log(half_[j] * (S(1) - t * t) + sq_eps);
    }
    if (logp) logp[r] = lp;
  }
}

template <class S>
void GaussianActorT<S>::meanAction(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                   GaussianActorWorkspace<S>& ws, S* act, int ld_act) const {
  net_.forward(params, obs, ld_obs, r0, r1, ws.mlp);
  const int A = act_dim_;
  const S* head = ws.mlp.output();
  for (int r = r0; r < r1; ++r) {
    const S* mu = head + static_cast<size_t>(r) * 2 * A;
    for (int j = 0; j < A; ++j) act[static_cast<size_t>(r) * ld_act + j] = centre_[j] + half_[j] * std::tanh(mu[j]);
  }
}

template <class S>
void GaussianActorT<S>::backward(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                 GaussianActorWorkspace<S>& ws, const S* dact, int ld_dact, S dlogp, S* grad) const {
  const int A = act_dim_;
  S* dhead = ws.mlp.outputGrad();
  const S sq_eps = static_cast<S>(kSquashEpsilon);
  for (int r = r0; r < r1; ++r) {
    const size_t o = static_cast<size_t>(r) * A;
    S* dmu = dhead + static_cast<size_t>(r) * 2 * A;
    S* dl = dmu + A;
    for (int j = 0; j < A; ++j) {
      const S t = ws.tanh_u[o + j];
      const S h = half_[j];
      const S one_m_t2 = S(1) - t * t;
      // dL/du: through the action (da/du = h (1 - t^2)) and through the squash correction,
      // d/du [-log(h (1 - t^2) + 1e-6)] = 2 h t (1 - t^2) / (h (1 - t^2) + 1e-6)
      const S gu = dact[static_cast<size_t>(r) * ld_dact + j] * h * one_m_t2 +
                   dlogp * S(2) * h * t * one_m_t2 / (h * one_m_t2 + sq_eps);
      dmu[j] = gu;
      // dL/dlog_std: u depends on it through std * eps; the Gaussian term adds -1 per log-prob
      // (its eps^2 part is constant under reparameterisation)
      dl[j] = ws.inside[o + j] != S(0) ? gu * ws.std_dev[o + j] * ws.eps[o + j] - dlogp : S(0);
    }
  }
  net_.backward(params, obs, ld_obs, r0, r1, ws.mlp, grad, nullptr, 0, 0, 0);
}

template <class S>
GaussianActorWorkspace<S>::GaussianActorWorkspace(const GaussianActorT<S>& actor, int max_rows)
    : mlp(actor.net(), max_rows),
      tanh_u(static_cast<size_t>(max_rows) * actor.actDim()),
      std_dev(static_cast<size_t>(max_rows) * actor.actDim()),
      eps(static_cast<size_t>(max_rows) * actor.actDim()),
      inside(static_cast<size_t>(max_rows) * actor.actDim()) {}

template class GaussianActorT<float>;
template class GaussianActorT<double>;
template class GaussianActorWorkspace<float>;
template class GaussianActorWorkspace<double>;

GaussianPolicy::GaussianPolicy(const GaussianActor& actor, const float* params)
    : actor_(actor),
      params_(params),
      ws_(actor_, 1),
      obs_(actor.obsDim()),
      eps_(actor.actDim()),
      act_(actor.actDim()) {}

double GaussianPolicy::act(const float* params, const double* obs, double* action, Rng& rng) {
  assert(params != nullptr);
  for (int i = 0; i < actor_.obsDim(); ++i) obs_[i] = static_cast<float>(obs[i]);
  for (int j = 0; j < actor_.actDim(); ++j) eps_[j] = static_cast<float>(rng.normal());
  float logp = 0;
  actor_.sample(params, obs_.data(), actor_.obsDim(), 0, 1, eps_.data(), ws_, act_.data(), actor_.actDim(), &logp);
  const ActionBox& b = actor_.box();
  for (int j = 0; j < actor_.actDim(); ++j) action[j] = clampToBox(act_[j], b.low[j], b.high[j]);
  return logp;
}

void GaussianPolicy::actDeterministic(const float* params, const double* obs, double* action) {
  assert(params != nullptr);
  for (int i = 0; i < actor_.obsDim(); ++i) obs_[i] = static_cast<float>(obs[i]);
  actor_.meanAction(params, obs_.data(), actor_.obsDim(), 0, 1, ws_, act_.data(), actor_.actDim());
  const ActionBox& b = actor_.box();
  for (int j = 0; j < actor_.actDim(); ++j) action[j] = clampToBox(act_[j], b.low[j], b.high[j]);
}

}  // namespace cemsac::rl
