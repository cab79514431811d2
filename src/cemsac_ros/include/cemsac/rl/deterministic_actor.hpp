// The deterministic (TD3) actor: obs -> hidden -> A, a = centre + h * tanh(y), scaled to any
// action box (h = (high - low) / 2; the +-0.4 Humanoid box works, unlike the CEM-RL code's
// integer max_action). Hidden activation: tanh by default, CEM-RL's actor (models.py: torch.tanh
// after each hidden layer); any nn::Activation can be given.
//
// DeterministicActorT is the const architecture, parameters a caller-owned flat buffer (the CEM
// genome), DeterministicActorWorkspace the per-row intermediates; DeterministicPolicy acts on
// one observation with a given genome.
#pragma once

#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/action_box.hpp"

namespace cemsac::rl {

template <class S>
class DeterministicActorWorkspace;

template <class S>
class DeterministicActorT {
 public:
  DeterministicActorT(int obs_dim, const ActionBox& box, const std::vector<int>& hidden,
                      nn::Activation activation = nn::Activation::kTanh);

  int obsDim() const { return net_.inputSize(); }
  int actDim() const { return net_.outputSize(); }
  const ActionBox& box() const { return box_; }
  const nn::MlpT<S>& net() const { return net_; }
  size_t paramCount() const { return net_.paramCount(); }

  void initialize(S* params, nn::Init init, Rng& rng) const;

  // Rows [r0, r1): a = centre + h * tanh(net(obs)), written to act + r*ld_act.
  void forward(const S* params, const S* obs, int ld_obs, int r0, int r1, DeterministicActorWorkspace<S>& ws, S* act,
               int ld_act) const;

  // After forward() of the same rows: dL/da at dact + r*ld_dact -> dL/dparams into grad
  // (paramCount(), overwritten).
  void backward(const S* params, const S* obs, int ld_obs, int r0, int r1, DeterministicActorWorkspace<S>& ws,
                const S* dact, int ld_dact, S* grad) const;

 private:
  nn::MlpT<S> net_;
  ActionBox box_;
  std::vector<S> centre_, half_;
};

template <class S>
class DeterministicActorWorkspace {
 public:
  // gemm: the backend of its network layers (float; OpenBLAS fp32 by default)
  DeterministicActorWorkspace(const DeterministicActorT<S>& actor, int max_rows,
                              const nn::GemmConfig& gemm = nn::GemmConfig{});
  int maxRows() const { return mlp.maxRows(); }
  nn::MlpWorkspace<S> mlp;
  std::vector<S> tanh_y;  // per row and dimension, for backward()
};

using DeterministicActor = DeterministicActorT<float>;

// Acts with one genome on one observation, allocation-free; one per env slot/thread. The genome
// pointer is not copied and must stay valid while used. Actions are clamped to the box (float
// rounding of centre + h * tanh can land a hair outside it).
class DeterministicPolicy {
 public:
  // gemm: the backend of its one-row workspace (OpenBLAS fp32 by default)
  explicit DeterministicPolicy(const DeterministicActor& actor, const float* params = nullptr,
                               const nn::GemmConfig& gemm = nn::GemmConfig{});
  void setParameters(const float* params) { params_ = params; }
  const float* parameters() const { return params_; }
  int obsDim() const { return actor_.obsDim(); }
  int actDim() const { return actor_.actDim(); }
  // obs: obsDim() doubles; action: actDim() doubles.
  void act(const double* obs, double* action) { act(params_, obs, action); }
  void act(const float* params, const double* obs, double* action);

 private:
  DeterministicActor actor_;
  const float* params_;
  DeterministicActorWorkspace<float> ws_;
  std::vector<float> obs_, act_;
};

}  // namespace cemsac::rl
