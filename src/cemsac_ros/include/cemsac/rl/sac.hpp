// Soft actor-critic (Algorithm 1 of the paper; shared/spec/algorithms.md), one gradient update
// at a time on a sampled batch. ROS-free; the trainer drives it.
//
// One update() on a batch (s, a, r, s', terminated), in this order:
//   1. critic step: a' ~ pi(.|s') (noise eps'), y = r + gamma (1 - terminated)
//      (min_j Q'_j(s', a') - alpha log pi(a'|s')); L_Q = mean (Q1(s,a) - y)^2 + mean (Q2(s,a) - y)^2;
//      one Adam step on both critics. Truncation is bootstrapped (only `terminated` masks).
//   2. actor step (with the updated critics): a~ ~ pi(.|s) (noise eps),
//      L_pi = mean (alpha log pi(a~|s) - min(Q1, Q2)(s, a~)); one Adam step on the actor. The
//      min routes the gradient to Q1 where Q1 <= Q2, else to Q2.
//   3. alpha step (kAuto only): J = -log alpha (mean log pi(a~|s) + target_entropy).
//   4. Polyak on the critic targets, tau. (Computed in the critic step's Adam pass: steps 2-3
//      neither change the critics nor read the targets, so the result is that of doing it last.)
// Randomness, fixed order: update() draws eps' (batch x act_dim normals, row-major) and then eps
// (batch x act_dim), all from the rng it is given, before any computation, whatever the thread
// count. Initialisation draws the actor, then Q1, then Q2 from init_rng.
//
// Threads (SacConfig::threads): with T = 2 (the 2-core case) each thread owns one critic
// (forward and backward over the whole batch, its own gradient, Adam and Polyak range) and the
// actor's work is split into two row blocks; any other T > 1 splits the batch into T row blocks,
// each thread with its own gradient buffer, and optimiser steps split the parameter range.
// OpenBLAS is pinned to 1 thread (process-wide) by the constructor.
// Results are deterministic for a given T, and differ between T only by float summation order.
// No heap allocation happens inside update(): every buffer is sized at construction.
#pragma once

#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/nn/adam.hpp"
#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/action_box.hpp"
#include "cemsac/rl/batch.hpp"
#include "cemsac/rl/critic.hpp"
#include "cemsac/rl/critic_ensemble.hpp"
#include "cemsac/rl/gaussian_actor.hpp"
#include "cemsac/rl/temperature.hpp"
#include "cemsac/util/thread_team.hpp"

namespace cemsac::rl {

// Defaults: paper Table II and the spec.
struct SacConfig {
  std::vector<int> hidden{256, 256};                     // hidden sizes of the actor and of each critic
  double actor_lr = 1e-3;                                // Adam learning rate of the actor
  double critic_lr = 1e-3;                               // Adam learning rate of the critics
  double gamma = 0.99;                                   // discount, in [0, 1]
  double tau = 0.005;                                    // Polyak factor of the critic targets, in (0, 1]
  int batch_size = 256;                                  // largest batch update() accepts (workspaces are sized by it)
  AlphaStrategy alpha_strategy = AlphaStrategy::kFixed;  // fixed alpha or automatic tuning
  double alpha = 0.05;                      // the fixed alpha, or the initial alpha of kAuto (paper 0.05; code 0.2)
  std::optional<double> target_entropy;     // kAuto target entropy; unset: -act_dim
  double alpha_lr = 3e-4;                   // Adam learning rate of log alpha (kAuto)
  int threads = 1;                          // threads per update, 1..8 (2 on a 2-core machine)
  nn::Init init = nn::Init::kTorchDefault;  // initialisation of all networks
  // GEMM backend and precision of the float networks (their plans split rows for `threads`
  // above, whatever gemm.threads says); OpenBLAS fp32 by default. The agent's own: two agents
  // in one process may use different backends.
  nn::GemmConfig gemm;

  // Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
  double resolvedTargetEntropy(int act_dim) const { return target_entropy ? *target_entropy : -act_dim; }
};

// What one update() did; losses are those before the step.
struct SacUpdateStats {
  double critic_loss = 0;  // mean (Q1 - y)^2 + mean (Q2 - y)^2
  double actor_loss = 0;   // mean (alpha log pi - min Q)
  double alpha = 0;        // alpha after this update (the value the next update uses)
  double entropy = 0;      // -mean log pi(a~|s) of the actor step's sample
  double q_mean = 0;       // mean of (Q1(s,a) + Q2(s,a)) / 2 over the batch, before the step
  double alpha_loss = 0;   // J(log alpha) before the alpha step; 0 for kFixed
};

template <class S>
class SacT {
 public:
  SacT(int obs_dim, const ActionBox& box, const SacConfig& config, Rng& init_rng);
  ~SacT();
  SacT(const SacT&) = delete;
  SacT& operator=(const SacT&) = delete;

  // One update on batch (1 <= batch.size <= config.batch_size; dims must match: throws
  // std::invalid_argument otherwise). rng: the update's noise stream (see the header comment).
  SacUpdateStats update(const BatchView<S>& batch, Rng& rng);

  int obsDim() const { return obs_dim_; }
  int actDim() const { return act_dim_; }
  const SacConfig& config() const { return config_; }

  // The actor: the genome is the flat buffer of all its parameters (both heads).
  const GaussianActorT<S>& actor() const { return actor_; }
  size_t actorParamCount() const { return actor_.paramCount(); }
  const S* actorParameters() const { return actor_params_.data(); }
  S* mutableActorParameters() { return actor_params_.data(); }
  void setActorParameters(const S* genome);
  // A fresh actor optimiser (CEM-SAC gives every clone one); the critics' optimiser persists.
  void resetActorOptimizer() { actor_adam_.reset(); }
  const nn::AdamT<S>& actorOptimizer() const { return actor_adam_; }

  TwinCriticT<S>& critics() { return critic_.twin(); }
  const TwinCriticT<S>& critics() const { return critic_.twin(); }
  const Temperature& temperature() const { return temperature_; }
  double alpha() const { return temperature_.alpha(); }

  // The pieces of update(), single-threaded over the whole batch, on the same code paths (for
  // tests and diagnostics; they change no parameters). eps arrays: batch.size x act_dim.
  // criticTargets: y into y[batch.size]. criticLoss: L_Q, and dL_Q/d(both critics) into grad
  // (critics().totalParamCount(), or nullptr). actorLoss: L_pi with the current critics, and
  // dL_pi/d(actor) into grad (actorParamCount(), or nullptr); mean log pi into *mean_logp.
  void criticTargets(const BatchView<S>& batch, const S* eps_next, S* y);
  double criticLoss(const BatchView<S>& batch, const S* eps_next, S* grad);
  double actorLoss(const BatchView<S>& batch, const S* eps, S* grad, double* mean_logp = nullptr);

  // Checkpoint: actor, actor Adam, critics (with targets and Adam), temperature. load() requires
  // the same dimensions and hidden sizes (throws std::runtime_error otherwise).
  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  struct alignas(64) Partial {
    double actor_loss = 0, logp_sum = 0;
  };
  void checkBatch(const BatchView<S>& b) const;
  // a' ~ pi(.|s') of rows [r0, r1) into the critics' target input, log pi into logp_next_
  void targetActions(const BatchView<S>& b, int r0, int r1);
  void actorRows(const BatchView<S>& b, S alpha, int r0, int r1, int slot, bool obs_ready);
  void actorTwoThreads(const BatchView<S>& b, S alpha, const uint64_t* words_pi);
  // eps rows [r0, r1) (act_dim values each) from their Rng words (Rng::normalFromWords).
  void noiseRows(S* eps, const uint64_t* words, int r0, int r1) const;

  int obs_dim_, act_dim_;
  SacConfig config_;
  GaussianActorT<S> actor_;
  std::vector<S> actor_params_;
  std::vector<std::vector<S>> actor_grads_;
  nn::AdamT<S> actor_adam_;
  CriticEnsembleT<S> critic_;  // with the thread team; its input [s | a] becomes [s | a~] in the actor step
  Temperature temperature_;
  GaussianActorWorkspace<S> ws_next_, ws_pi_;
  std::vector<S> eps_next_, eps_pi_;
  // update()'s noise as Rng words: eps' then eps, two words per value, in stream order
  std::vector<uint64_t> noise_words_;
  std::vector<S> logp_next_, logp_pi_, dact_, dact2_;
  std::vector<Partial> partial_;
};

using Sac = SacT<float>;

}  // namespace cemsac::rl
