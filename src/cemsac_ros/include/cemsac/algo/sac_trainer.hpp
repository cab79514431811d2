// The SAC baseline (Algorithm 1): warm-up with uniform random actions (warmup_steps, counted or
// not: warmup_counted), then training episodes with updates_per_step updates per env step; a
// learning-curve point (eval_episodes deterministic episodes) every eval_every counted steps.
// One runGeneration() trains until the next multiple k * eval_every of the counted steps, finishing the
// episode in progress (so that a checkpoint never holds half an episode), then evaluates: each
// point is the first episode end at or after its multiple, and an overshoot does not delay the
// next one. Each training episode's return is
// reported as a fitness with origin "rl".
#pragma once

#include <memory>

#include <cemsac/rl/gaussian_actor.hpp>
#include <cemsac/rl/sac.hpp>

#include "cemsac/algo/algorithm.hpp"
#include "cemsac/algo/sac_updater.hpp"
#include "cemsac/algo/trainer.hpp"

namespace cemsac::algo {

class SacTrainer : public Trainer {
 public:
  SacTrainer(const TrainerConfig& config, Env& env);
  GenerationStats runGeneration() override;
  PolicyFn evaluationPolicy(const std::string& which) const override;
  const rl::Sac& sac() const { return *sac_; }

 protected:
  void saveState(std::ostream& os) const override;
  void loadState(std::istream& is) override;

 private:
  void runUpdates();

  std::unique_ptr<rl::Sac> sac_;
  rl::GaussianPolicy policy_;
  SacUpdater updater_;
};

// The registry's record of SAC (algo/algorithm.hpp): its defaults, checks and factory.
Algorithm sacAlgorithm();

}  // namespace cemsac::algo
