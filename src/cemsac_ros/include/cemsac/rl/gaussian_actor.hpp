// The stochastic (SAC) actor: obs -> hidden (ReLU) -> two heads, mean and log-std, tanh-squashed
// Gaussian scaled to the action box.
//
//   [mu, l] = net(obs)                      (the output layer is 2A wide: rows 0..A-1 of its
//                                            weight and bias are the mean head, A..2A-1 the
//                                            log-std head, exactly two heads fused in one GEMM,
//                                            as PyTorch's mlp(obs, 2A).chunk(2))
//   log_std = clamp(l, -20, 2), std = exp(log_std)
//   u = mu + std * eps,  eps ~ N(0, I) given by the caller (reparameterisation)
//   a = centre + h * tanh(u),  h = (high - low) / 2, centre = (high + low) / 2
//   log pi(a|s) = sum_j [ -eps_j^2/2 - log_std_j - log(2 pi)/2 ]
//                 - sum_j log( h_j (1 - tanh(u_j)^2) + 1e-6 )        (spec: squash correction
//                                                                      with the box scale)
//   deterministic action = centre + h * tanh(mu)
// The clamp passes gradient inside [-20, 2] (bounds inclusive, as torch.clamp) and none outside.
//
// GaussianActorT is the const architecture; parameters are a caller-owned flat buffer (the CEM
// genome: both heads included); GaussianActorWorkspace holds per-row intermediates.
// GaussianPolicy is the light object that acts on one observation with a given genome.
#pragma once

#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/action_box.hpp"

namespace cemsac::rl {

template <class S>
class GaussianActorWorkspace;

template <class S>
class GaussianActorT {
 public:
  static constexpr double kLogStdMin = -20.0;
  static constexpr double kLogStdMax = 2.0;
  static constexpr double kSquashEpsilon = 1e-6;

  GaussianActorT(int obs_dim, const ActionBox& box, const std::vector<int>& hidden);

  int obsDim() const { return net_.inputSize(); }
  int actDim() const { return act_dim_; }
  const ActionBox& box() const { return box_; }
  const nn::MlpT<S>& net() const { return net_; }
  size_t paramCount() const { return net_.paramCount(); }

  void initialize(S* params, nn::Init init, Rng& rng) const;

  // Rows [r0, r1): reads obs rows (leading dimension ld_obs) and eps rows (eps + r*A), writes the
  // squashed, scaled action to act + r*ld_act and log pi to logp[r] (logp may be nullptr).
  void sample(const S* params, const S* obs, int ld_obs, int r0, int r1, const S* eps, GaussianActorWorkspace<S>& ws,
              S* act, int ld_act, S* logp) const;

  // Rows [r0, r1): a = centre + h * tanh(mu).
  void meanAction(const S* params, const S* obs, int ld_obs, int r0, int r1, GaussianActorWorkspace<S>& ws, S* act,
                  int ld_act) const;

  // After sample() of the same rows, for a loss L whose dependence on the actor is through the
  // actions (dL/da at dact + r*ld_dact) and through dlogp * sum_r log pi_r: writes dL/dparams
  // into grad (paramCount(), overwritten).
  void backward(const S* params, const S* obs, int ld_obs, int r0, int r1, GaussianActorWorkspace<S>& ws, const S* dact,
                int ld_dact, S dlogp, S* grad) const;

 private:
  nn::MlpT<S> net_;
  ActionBox box_;
  int act_dim_;
  std::vector<S> centre_, half_;
};

template <class S>
class GaussianActorWorkspace {
 public:
  // gemm: the backend of its network layers (float; OpenBLAS fp32 by default)
  GaussianActorWorkspace(const GaussianActorT<S>& actor, int max_rows, const nn::GemmConfig& gemm = nn::GemmConfig{});
  int maxRows() const { return mlp.maxRows(); }
  nn::MlpWorkspace<S> mlp;
  // per row and action dimension, kept for backward(): tanh(u), std, eps, clamp-inside flag
  std::vector<S> tanh_u, std_dev, eps, inside;
};

using GaussianActor = GaussianActorT<float>;

// Acts with one genome on one observation at a time, allocation-free; cheap to create one per
// env slot (it copies the small architecture description and owns a one-row workspace). The
// genome is not copied: setParameters()/act(params, ...) take a pointer that must stay valid
// while it is used. Not thread-safe per object; use one per thread. Actions are returned as
// double and clamped to the box (float rounding of centre + h * tanh can land a hair outside).
class GaussianPolicy {
 public:
  // gemm: the backend of its one-row workspace (OpenBLAS fp32 by default)
  explicit GaussianPolicy(const GaussianActor& actor, const float* params = nullptr,
                          const nn::GemmConfig& gemm = nn::GemmConfig{});

  void setParameters(const float* params) { params_ = params; }
  const float* parameters() const { return params_; }
  int obsDim() const { return actor_.obsDim(); }
  int actDim() const { return actor_.actDim(); }

  // Stochastic action a ~ pi(.|obs): draws actDim() normals from rng, in dimension order.
  // obs: obsDim() doubles; action: actDim() doubles (inside the box). Returns log pi(a|obs).
  double act(const double* obs, double* action, Rng& rng) { return act(params_, obs, action, rng); }
  double act(const float* params, const double* obs, double* action, Rng& rng);
  // Deterministic action centre + h * tanh(mu) (evaluation episodes).
  void actDeterministic(const double* obs, double* action) { actDeterministic(params_, obs, action); }
  void actDeterministic(const float* params, const double* obs, double* action);

 private:
  GaussianActor actor_;
  const float* params_;
  GaussianActorWorkspace<float> ws_;
  std::vector<float> obs_, eps_, act_;
};

}  // namespace cemsac::rl
