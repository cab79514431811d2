// The CEM baseline (Algorithm 2): each generation samples `population` actors from the separable
// CEM distribution, evaluates each for one deterministic episode (counted, not stored: CEM keeps
// no replay buffer), updates the distribution from the top half, and evaluates the mean actor
// (eval_every: after every generation, or every so many counted steps).
#pragma once

#include <memory>

#include <cemsac/es/sep_cem.hpp>
#include <cemsac/rl/deterministic_actor.hpp>

#include "cemsac/algo/algorithm.hpp"
#include "cemsac/algo/trainer.hpp"

namespace cemsac::algo {

class CemTrainer : public Trainer {
 public:
  CemTrainer(const TrainerConfig& config, Env& env);
  GenerationStats runGeneration() override;
  PolicyFn evaluationPolicy(const std::string& which) const override;
  const es::SepCem& cem() const { return *cem_; }

 protected:
  void saveState(std::ostream& os) const override;
  void loadState(std::istream& is) override;

 private:
  rl::DeterministicActor actor_;
  rl::DeterministicPolicy policy_;
  std::unique_ptr<es::SepCem> cem_;
};

// The registry's record of CEM (algo/algorithm.hpp): its defaults, checks and factory.
Algorithm cemAlgorithm();

}  // namespace cemsac::algo
