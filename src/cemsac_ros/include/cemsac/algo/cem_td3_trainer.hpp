// The CEM-TD3 baseline (Algorithm 3, CEM-RL): each generation samples `population` actors
// (mirrored pairs); once td3_start_steps counted steps have been made, the first N/2 are each
// loaded into the TD3 actor and target actor with a fresh actor optimiser and trained with
// (2 * actor_steps) / N critic updates then actor_steps actor updates (actor_steps = counted
// steps of the previous generation), then written back. All N are evaluated (one deterministic
// episode each, counted and stored, time-limit transitions stored as truncated), the top N/2
// update the distribution, and the mean actor is evaluated when due. The deterministic actor is
// scaled to any box, so the +-0.4 Humanoid tasks work (the CEM-RL code cannot act on them).
#pragma once

#include <memory>

#include <cemsac/es/sep_cem.hpp>
#include <cemsac/rl/deterministic_actor.hpp>
#include <cemsac/rl/td3.hpp>

#include "cemsac/algo/algorithm.hpp"
#include "cemsac/algo/trainer.hpp"

namespace cemsac::algo {

class CemTd3Trainer : public Trainer {
 public:
  CemTd3Trainer(const TrainerConfig& config, Env& env);
  GenerationStats runGeneration() override;
  PolicyFn evaluationPolicy(const std::string& which) const override;
  const es::SepCem& cem() const { return *cem_; }
  const rl::Td3& td3() const { return *td3_; }

 protected:
  void saveState(std::ostream& os) const override;
  void loadState(std::istream& is) override;

 private:
  std::unique_ptr<rl::Td3> td3_;
  rl::DeterministicPolicy policy_;
  std::unique_ptr<es::SepCem> cem_;
  rl::Batch batch_;
  int64_t actor_steps_ = 0;
};

// The registry's record of CEM-TD3 (algo/algorithm.hpp): its defaults, checks and factory.
Algorithm cemTd3Algorithm();

}  // namespace cemsac::algo
