// CEM-SAC (Algorithm 4 of the paper): per generation, N/2 actors sampled from the separable CEM
// distribution are evaluated (f_CEM); each is cloned and trained by SAC training episodes, each
// followed by a scoring episode (f_RL), until the stop rule fires; the N/2 samples and N/2 trained
// clones are merged, the top N/2 update the distribution, and the mean actor is evaluated.
//
// Stop rules (config.stop_rule): beat_cem (paper): after each training episode and its scoring
// episode, stop when f_RL > f_CEM, or after max_training_episodes episodes or actor_step_budget
// training steps. blocks (reference code): block_episodes training episodes, then one scoring
// episode; stop when the score reaches block_factor * f_CEM or the training steps reach
// actor_step_budget, checked at block ends only.
//
// Counted and stored: CEM episodes, SAC training steps, scoring episodes. Mean-policy evaluation
// episodes are neither. The critics are shared by all clones and persist across generations; each
// clone gets a fresh actor optimiser. The initial CEM mean is the SAC actor's initialisation.
#pragma once

#include <memory>

#include <cemsac/es/sep_cem.hpp>
#include <cemsac/rl/gaussian_actor.hpp>
#include <cemsac/rl/sac.hpp>

#include "cemsac/algo/algorithm.hpp"
#include "cemsac/algo/sac_updater.hpp"
#include "cemsac/algo/trainer.hpp"

namespace cemsac::algo {

class CemSacTrainer : public Trainer {
 public:
  CemSacTrainer(const TrainerConfig& config, Env& env);
  GenerationStats runGeneration() override;
  PolicyFn evaluationPolicy(const std::string& which) const override;

  const es::SepCem& cem() const { return *cem_; }
  const rl::Sac& sac() const { return *sac_; }
  // The merged population of the last generation (N/2 samples, then the trained clones) and
  // its fitness, as given to the CEM update.
  const std::vector<std::vector<float>>& lastPopulation() const { return last_population_; }
  const std::vector<double>& lastFitness() const { return last_fitness_; }
  // Updates per env step right now (the paper's 2 -> 3 schedule, or the code's 1 -> 2).
  int updatesPerStep() const;

 protected:
  void saveState(std::ostream& os) const override;
  void loadState(std::istream& is) override;

 private:
  // SAC training of one clone in place; returns f_RL (and the scoring episode's length).
  double trainClone(std::vector<float>& genome, double f_cem, int& score_length, bool& trained);
  PolicyFn actingPolicy(const float* params, bool stochastic);
  void sacUpdates();

  rl::ActionBox box_;
  std::unique_ptr<rl::Sac> sac_;
  std::unique_ptr<es::SepCem> cem_;
  rl::GaussianPolicy policy_;
  SacUpdater updater_;
  std::vector<std::vector<float>> last_population_;
  std::vector<double> last_fitness_;
};

// The registry's record of CEM-SAC (algo/algorithm.hpp): its defaults, checks and factory.
Algorithm cemSacAlgorithm();

}  // namespace cemsac::algo
