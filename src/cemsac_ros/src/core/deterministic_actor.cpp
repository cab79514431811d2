#include "cemsac/rl/deterministic_actor.hpp"

#include <cassert>
#include <cmath>

namespace cemsac::rl {

namespace {
int validatedDim(const ActionBox& box) {
  box.validate();
  return box.dim();
}
}  // namespace

template <class S>
DeterministicActorT<S>::DeterministicActorT(int obs_dim, const ActionBox& box, const std::vector<int>& hidden,
                                            nn::Activation activation)
    : net_(obs_dim, hidden, validatedDim(box), activation), box_(box) {
  for (int j = 0; j < box.dim(); ++j) {
    centre_.push_back(static_cast<S>(box.centre(j)));
    half_.push_back(static_cast<S>(box.halfWidth(j)));
  }
}

template <class S>
void DeterministicActorT<S>::initialize(S* params, nn::Init init, Rng& rng) const {
  net_.initialize(params, init, rng);
}

template <class S>
void DeterministicActorT<S>::forward(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                     DeterministicActorWorkspace<S>& ws, S* act, int ld_act) const {
  assert(r1 <= ws.maxRows());
  net_.forward(params, obs, ld_obs, r0, r1, ws.mlp);
  const int A = actDim();
  const S* y = ws.mlp.output();
  for (int r = r0; r < r1; ++r) {
    const size_t o = static_cast<size_t>(r) * A;
    for (int j = 0; j < A; ++j) {
      const S t = std::tanh(y[o + j]);
      ws.tanh_y[o + j] = t;
      act[static_cast<size_t>(r) * ld_act + j] = centre_[j] + half_[j] * t;
    }
  }
}

template <class S>
void DeterministicActorT<S>::backward(const S* params, const S* obs, int ld_obs, int r0, int r1,
                                      DeterministicActorWorkspace<S>& ws, const S* dact, int ld_dact, S* grad) const {
  const int A = actDim();
  S* dy = ws.mlp.outputGrad();
  for (int r = r0; r < r1; ++r) {
    const size_t o = static_cast<size_t>(r) * A;
    for (int j = 0; j < A; ++j) {
      const S t = ws.tanh_y[o + j];
      dy[o + j] = dact[static_cast<size_t>(r) * ld_dact + j] * half_[j] * (S(1) - t * t);
    }
  }
  net_.backward(params, obs, ld_obs, r0, r1, ws.mlp, grad, nullptr, 0, 0, 0);
}

template <class S>
DeterministicActorWorkspace<S>::DeterministicActorWorkspace(const DeterministicActorT<S>& actor, int max_rows)
    : mlp(actor.net(), max_rows), tanh_y(static_cast<size_t>(max_rows) * actor.actDim()) {}

template class DeterministicActorT<float>;
template class DeterministicActorT<double>;
template class DeterministicActorWorkspace<float>;
template class DeterministicActorWorkspace<double>;

DeterministicPolicy::DeterministicPolicy(const DeterministicActor& actor, const float* params)
    : actor_(actor), params_(params), ws_(actor_, 1), obs_(actor.obsDim()), act_(actor.actDim()) {}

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
