#include "cemsac/rl/gaussian_actor.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>

#include "cemsac/util/eigen_maps.hpp"

namespace cemsac::rl {

namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;  // log(2 pi) / 2
// float rounding of centre + h * tanh can land a hair outside a box such as +-0.4
double clampToBox(double a, double lo, double hi) { return a < lo ? lo : (a > hi ? hi : a); }
}  // namespace

template <class S>
GaussianActorT<S>::GaussianActorT(int obs_dim, const ActionBox& box, const std::vector<int>& hidden)
    : net_(obs_dim, hidden, 2 * box.validatedDim()),
      box_(box),
      act_dim_(box.dim()),
      centre_(box.centres<S>()),
      half_(box.halfWidths<S>()) {}

template <class S>
void GaussianActorT<S>::initialize(S* params, nn::Init init, Rng& rng) const {
  net_.initialize(params, init, rng);
}

template <class S>
void GaussianActorT<S>::sample(const S* params, const S* obs, int ld_obs, int r0, int r1, const S* eps,
                               GaussianActorWorkspace<S>& ws, S* act, int ld_act, S* logp) const {
  assert(r1 <= ws.maxRows());
  net_.forward(params, obs, ld_obs, r0, r1, ws.mlp);
  const int A = act_dim_, n = r1 - r0;
  if (n <= 0) return;
  const size_t o = static_cast<size_t>(r0) * A;
  // the two heads: columns 0..A-1 of the output rows are mu, A..2A-1 the raw log-std
  const util::maps::ConstRows<S> head =
      util::maps::rows(static_cast<const S*>(ws.mlp.output()) + 2 * o, n, 2 * A, 2 * A);
  const auto mu = head.leftCols(A);
  const auto l = head.rightCols(A);
  util::maps::Rows<S> t = util::maps::rows(ws.tanh_u.data() + o, n, A, A),
                      sd = util::maps::rows(ws.std_dev.data() + o, n, A, A),
                      e = util::maps::rows(ws.eps.data() + o, n, A, A),
                      inside = util::maps::rows(ws.inside.data() + o, n, A, A);
  const S lo = static_cast<S>(kLogStdMin), hi = static_cast<S>(kLogStdMax);
  // the clamp keeps a NaN (comparisons are false), so divergence stays visible
  const auto log_std = (l < lo).select(lo, (l > hi).select(hi, l));
  e = util::maps::rows(eps + o, n, A, A);
  sd = log_std.unaryExpr(util::maps::StdExp());
  t = (mu + sd * e).unaryExpr(util::maps::StdTanh());
  inside = (l >= lo && l <= hi).template cast<S>();
  util::maps::rows(act + static_cast<size_t>(r0) * ld_act, n, A, ld_act) =
      (t.rowwise() * util::maps::rowVec(half_.data(), A)).rowwise() + util::maps::rowVec(centre_.data(), A);
  if (!logp) return;
  // log pi, summed dimension by dimension (the order of the per-row loop this replaced)
  const S half_log_2pi = static_cast<S>(kHalfLog2Pi), sq_eps = static_cast<S>(kSquashEpsilon);
  util::maps::Vec<S> lp = util::maps::vec(logp + r0, n);
  lp.setZero();
  for (int j = 0; j < A; ++j) {
    lp += S(-0.5) * e.col(j) * e.col(j) - log_std.col(j) - half_log_2pi -
          (half_[j] * (S(1) - t.col(j).square()) + sq_eps).unaryExpr(util::maps::StdLog());
  }
}

template <class S>
void GaussianActorT<S>::meanAction(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                   GaussianActorWorkspace<S>& ws, S* act, int ld_act) const {
  net_.forward(params, obs, ld_obs, r0, r1, ws.mlp);
  const int A = act_dim_, n = r1 - r0;
  if (n <= 0) return;
  const util::maps::ConstRows<S> head =
      util::maps::rows(static_cast<const S*>(ws.mlp.output()) + static_cast<size_t>(r0) * 2 * A, n, 2 * A, 2 * A);
  util::maps::rows(act + static_cast<size_t>(r0) * ld_act, n, A, ld_act) =
      (head.leftCols(A).unaryExpr(util::maps::StdTanh()).rowwise() * util::maps::rowVec(half_.data(), A)).rowwise() +
      util::maps::rowVec(centre_.data(), A);
}

template <class S>
void GaussianActorT<S>::backward(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                 GaussianActorWorkspace<S>& ws, const S* dact, int ld_dact, S dlogp, S* grad) const {
  const int A = act_dim_, n = r1 - r0;
  if (n > 0) {
    const size_t o = static_cast<size_t>(r0) * A;
    const util::maps::ConstRows<S> t = util::maps::rows(static_cast<const S*>(ws.tanh_u.data()) + o, n, A, A),
                                   sd = util::maps::rows(static_cast<const S*>(ws.std_dev.data()) + o, n, A, A),
                                   e = util::maps::rows(static_cast<const S*>(ws.eps.data()) + o, n, A, A),
                                   inside = util::maps::rows(static_cast<const S*>(ws.inside.data()) + o, n, A, A),
                                   da = util::maps::rows(dact + static_cast<size_t>(r0) * ld_dact, n, A, ld_dact);
    util::maps::Rows<S> dhead = util::maps::rows(ws.mlp.outputGrad() + 2 * o, n, 2 * A, 2 * A);
    auto dmu = dhead.leftCols(A);
    auto dl = dhead.rightCols(A);
    const S sq_eps = static_cast<S>(kSquashEpsilon);
    // dimension by dimension, so that h is a scalar in each expression
    for (int j = 0; j < A; ++j) {
      const S h = half_[j];
      const auto tj = t.col(j);
      const auto one_m_t2 = S(1) - tj.square();
      // dL/du: through the action (da/du = h (1 - t^2)) and through the squash correction,
      // d/du [-log(h (1 - t^2) + 1e-6)] = 2 h t (1 - t^2) / (h (1 - t^2) + 1e-6)
      dmu.col(j) = da.col(j) * h * one_m_t2 + dlogp * S(2) * h * tj * one_m_t2 / (h * one_m_t2 + sq_eps);
      // dL/dlog_std: u depends on it through std * eps; the Gaussian term adds -1 per log-prob
      // (its eps^2 part is constant under reparameterisation)
      dl.col(j) = (inside.col(j) != S(0)).select(dmu.col(j) * sd.col(j) * e.col(j) - dlogp, S(0));
    }
  }
  net_.backward(params, obs, ld_obs, r0, r1, ws.mlp, grad, nullptr, 0, 0, 0);
}

template <class S>
GaussianActorWorkspace<S>::GaussianActorWorkspace(const GaussianActorT<S>& actor, int max_rows,
                                                  const nn::GemmConfig& gemm)
    : mlp(actor.net(), max_rows, gemm),
      tanh_u(static_cast<size_t>(max_rows) * actor.actDim()),
      std_dev(static_cast<size_t>(max_rows) * actor.actDim()),
      eps(static_cast<size_t>(max_rows) * actor.actDim()),
      inside(static_cast<size_t>(max_rows) * actor.actDim()) {}

template class GaussianActorT<float>;
template class GaussianActorT<double>;
template class GaussianActorWorkspace<float>;
template class GaussianActorWorkspace<double>;

GaussianPolicy::GaussianPolicy(const GaussianActor& actor, const float* params, const nn::GemmConfig& gemm)
    : actor_(actor),
      params_(params),
      ws_(actor_, 1, gemm),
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
