#include "cemsac/rl/deterministic_actor.hpp"

#include <cassert>
#include <cmath>

#include "cemsac/util/eigen_maps.hpp"

namespace cemsac::rl {

template <class S>
DeterministicActorT<S>::DeterministicActorT(int obs_dim, const ActionBox& box, const std::vector<int>& hidden,
                                            nn::Activation activation)
    : net_(obs_dim, hidden, box.validatedDim(), activation),
      box_(box),
      centre_(box.centres<S>()),
      half_(box.halfWidths<S>()) {}

template <class S>
void DeterministicActorT<S>::initialize(S* params, nn::Init init, Rng& rng) const {
  net_.initialize(params, init, rng);
}

template <class S>
void DeterministicActorT<S>::forward(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                     DeterministicActorWorkspace<S>& ws, S* act, int ld_act) const {
  assert(r1 <= ws.maxRows());
  net_.forward(params, obs, ld_obs, r0, r1, ws.mlp);
  const int A = actDim(), n = r1 - r0;
  if (n <= 0) return;
  const size_t o = static_cast<size_t>(r0) * A;
  util::maps::Rows<S> t = util::maps::rows(ws.tanh_y.data() + o, n, A, A);
  t = util::maps::rows(static_cast<const S*>(ws.mlp.output()) + o, n, A, A).unaryExpr(util::maps::StdTanh());
  util::maps::rows(act + static_cast<size_t>(r0) * ld_act, n, A, ld_act) =
      (t.rowwise() * util::maps::rowVec(half_.data(), A)).rowwise() + util::maps::rowVec(centre_.data(), A);
}

template <class S>
void DeterministicActorT<S>::backward(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                      DeterministicActorWorkspace<S>& ws, const S* dact, int ld_dact, S* grad) const {
  const int A = actDim(), n = r1 - r0;
  if (n > 0) {
    const size_t o = static_cast<size_t>(r0) * A;
    const util::maps::ConstRows<S> t = util::maps::rows(static_cast<const S*>(ws.tanh_y.data()) + o, n, A, A);
    // dL/dy = dL/da * h * (1 - tanh(y)^2)
    util::maps::rows(ws.mlp.outputGrad() + o, n, A, A) =
        (util::maps::rows(dact + static_cast<size_t>(r0) * ld_dact, n, A, ld_dact).rowwise() *
         util::maps::rowVec(half_.data(), A)) *
        (S(1) - t.square());
  }
  net_.backward(params, obs, ld_obs, r0, r1, ws.mlp, grad, nullptr, 0, 0, 0);
}

template <class S>
DeterministicActorWorkspace<S>::DeterministicActorWorkspace(const DeterministicActorT<S>& actor, int max_rows,
                                                            const nn::GemmConfig& gemm)
    : mlp(actor.net(), max_rows, gemm), tanh_y(static_cast<size_t>(max_rows) * actor.actDim()) {}

template class DeterministicActorT<float>;
template class DeterministicActorT<double>;
template class DeterministicActorWorkspace<float>;
template class DeterministicActorWorkspace<double>;

DeterministicPolicy::DeterministicPolicy(const DeterministicActor& actor, const float* params,
                                         const nn::GemmConfig& gemm)
    : actor_(actor), params_(params), ws_(actor_, 1, gemm), obs_(actor.obsDim()), act_(actor.actDim()) {}

void DeterministicPolicy::act(const float* params, const double* obs, double* action) {
  assert(params != nullptr);
  for (int i = 0; i < actor_.obsDim(); ++i) obs_[i] = static_cast<float>(obs[i]);
  actor_.forward(params, obs_.data(), actor_.obsDim(), 0, 1, ws_, act_.data(), actor_.actDim());
  const ActionBox& b = actor_.box();
  for (int j = 0; j < actor_.actDim(); ++j) {
    const double a = act_[j];
    action[j] = a < b.low[j] ? b.low[j] : (a > b.high[j] ? b.high[j] : a);
  }
}

}  // namespace cemsac::rl
