// TD3 as CEM-TD3 (Algorithm 3) needs it: a deterministic tanh actor scaled to the box with a
// target actor, twin critics with targets, critic and actor updates callable separately
// (CEM-TD3 runs (2 * actor_steps) / N critic updates and actor_steps actor updates).
//
//   updateCritic(batch, rng): noise = clip(policy_noise * h * n, -noise_clip * h, noise_clip * h),
//     n ~ N(0, I) (batch x act_dim normals from rng, row-major, drawn first), h = box half-width
//     (Fujimoto's TD3 multiplies by max_action; identical to CEM-RL for a +-1 box, sane for +-0.4);
//     a' = clamp(pi'(s') + noise, low, high); y = r + gamma (1 - terminated) min_j Q'_j(s', a');
//     L = mean (Q1 - y)^2 + mean (Q2 - y)^2; one Adam step on both critics; Polyak on the
//     critic targets.
//   updateActor(batch): L = -mean Q1(s, pi(s)); one Adam step on the actor; Polyak on the
//     target actor.
// Truncation is bootstrapped; only `terminated` masks. Threads as in rl/sac.hpp (2 threads: one
// critic each in the critic update, row blocks for the actor; other counts: row blocks;
// deterministic for a given count; OpenBLAS pinned to 1 thread). No allocation in the updates.
// Initialisation draws the actor, then Q1, then Q2; the target actor starts as a copy.
#pragma once

#include <istream>
#include <memory>
#include <ostream>
#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/nn/adam.hpp"
#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/action_box.hpp"
#include "cemsac/rl/batch.hpp"
#include "cemsac/rl/critic.hpp"
#include "cemsac/rl/critic_ensemble.hpp"
#include "cemsac/rl/deterministic_actor.hpp"
#include "cemsac/util/thread_team.hpp"

namespace cemsac::rl {

// Defaults: the paper's CEM-TD3 column and the spec.
struct Td3Config {
  std::vector<int> hidden{256, 256};  // hidden sizes of the actor and of each critic (paper: 256-256)
  double actor_lr = 1e-3;             // Adam learning rate of the actor
  double critic_lr = 1e-3;            // Adam learning rate of the critics
  double gamma = 0.99;                // discount, in [0, 1]
  double tau = 0.005;                 // Polyak factor of all targets, in (0, 1]
  int batch_size = 100;               // largest batch the updates accept
  double policy_noise = 0.2;          // target smoothing std, fraction of the box half-width, >= 0
  double noise_clip = 0.5;            // smoothing noise clip, fraction of the half-width, >= 0
  int threads = 1;                    // threads per update, 1..8
  nn::Init init = nn::Init::kTorchDefault;
  // GEMM backend and precision of the float networks, as SacConfig::gemm
  nn::GemmConfig gemm;
  // Hidden activations as in CEM-RL (the paper keeps its settings; models.py: tanh in the
  // actor, F.leaky_relu with its default slope 0.01 in the critics).
  nn::Activation actor_activation = nn::Activation::kTanh;
  nn::Activation critic_activation = nn::Activation::kLeakyRelu;

  // Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
};

struct Td3CriticStats {
  double critic_loss = 0;  // mean (Q1 - y)^2 + mean (Q2 - y)^2, before the step
  double q_mean = 0;       // mean of (Q1 + Q2) / 2 on the batch's actions, before the step
};

struct Td3ActorStats {
  double actor_loss = 0;  // -mean Q1(s, pi(s)), before the step
};

template <class S>
class Td3T {
 public:
  Td3T(int obs_dim, const ActionBox& box, const Td3Config& config, Rng& init_rng);
  ~Td3T();
  Td3T(const Td3T&) = delete;
  Td3T& operator=(const Td3T&) = delete;

  Td3CriticStats updateCritic(const BatchView<S>& batch, Rng& rng);
  Td3ActorStats updateActor(const BatchView<S>& batch);

  int obsDim() const { return obs_dim_; }
  int actDim() const { return act_dim_; }
  const Td3Config& config() const { return config_; }

  const DeterministicActorT<S>& actor() const { return actor_; }
  size_t actorParamCount() const { return actor_.paramCount(); }
  const S* actorParameters() const { return actor_params_.data(); }
  const S* targetActorParameters() const { return actor_target_.data(); }
  // CEM-TD3: load an individual into the actor AND the target actor.
  void setActorParameters(const S* genome);
  void resetActorOptimizer() { actor_adam_.reset(); }
  const nn::AdamT<S>& actorOptimizer() const { return actor_adam_; }
  TwinCriticT<S>& critics() { return critic_.twin(); }
  const TwinCriticT<S>& critics() const { return critic_.twin(); }

  // Pieces of the updates, single-threaded, same code paths, no parameter change (tests).
  // noise: batch.size x act_dim standard normals (before scaling and clipping).
  void criticTargets(const BatchView<S>& batch, const S* noise, S* y);
  double criticLoss(const BatchView<S>& batch, const S* noise, S* grad);  // grad: totalParamCount or nullptr
  double actorLoss(const BatchView<S>& batch, S* grad);                   // grad: actorParamCount or nullptr

  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  struct alignas(64) Partial {
    double actor_loss = 0;
  };
  void checkBatch(const BatchView<S>& b) const;
  // the smoothed target actions of rows [r0, r1) into the critics' target input
  void targetActions(const BatchView<S>& b, int r0, int r1);
  void actorRows(const BatchView<S>& b, int r0, int r1, int slot);

  int obs_dim_, act_dim_;
  Td3Config config_;
  DeterministicActorT<S> actor_;
  std::vector<S> actor_params_, actor_target_;
  std::vector<std::vector<S>> actor_grads_;
  nn::AdamT<S> actor_adam_;
  CriticEnsembleT<S> critic_;  // with the thread team
  DeterministicActorWorkspace<S> ws_target_, ws_actor_;
  std::vector<S> noise_, low_, high_, half_;
  std::vector<S> xp_;  // the actor step's critic input [s | pi(s)]
  std::vector<S> dact_;
  std::vector<Partial> partial_;
};

using Td3 = Td3T<float>;

}  // namespace cemsac::rl
