// Policies over genomes, shared by the trainers: acting with a population's genomes, and
// evaluating a trained agent with a policy that owns its parameters.
#pragma once

#include <memory>
#include <type_traits>
#include <vector>

#include <cemsac/rl/deterministic_actor.hpp>
#include <cemsac/rl/gaussian_actor.hpp>

#include "cemsac/algo/trainer.hpp"

namespace cemsac::algo {

// Acts deterministically with the genome at params, through p's workspace. The genome is not
// copied: it must outlive the policy (a generation's population, the mean being evaluated).
inline Trainer::PolicyFn deterministicPolicy(rl::DeterministicPolicy& p, const float* params) {
  rl::DeterministicPolicy* policy = &p;
  return [policy, params](int, const double* obs, double* a, Rng&) { policy->act(params, obs, a); };
}

inline std::vector<Trainer::PolicyFn> deterministicPolicies(rl::DeterministicPolicy& p,
                                                            const std::vector<std::vector<float>>& genomes) {
  std::vector<Trainer::PolicyFn> out;
  for (const auto& g : genomes) out.push_back(deterministicPolicy(p, g.data()));
  return out;
}

// A deterministic policy that owns a copy of its genome and its one-row workspace, for
// evaluating a trained agent (evaluate.launch) independently of the trainer's own buffers.
template <class Policy, class Actor>
Trainer::PolicyFn ownedPolicy(const Actor& actor, const float* params, size_t count) {
  auto genome = std::make_shared<std::vector<float>>(params, params + count);
  auto policy = std::make_shared<Policy>(actor);
  return [genome, policy](int, const double* obs, double* a, Rng&) {
    if constexpr (std::is_same_v<Policy, rl::GaussianPolicy>) {
      policy->actDeterministic(genome->data(), obs, a);
    } else {
      policy->act(genome->data(), obs, a);
    }
  };
}

// The same with actions sampled from the Gaussian actor, a ~ pi(.|obs), from the episode's own
// noise stream: the policy SAC trains with (evaluate.launch policy:=actor_stochastic), for
// telling a collapse of the deterministic policy from one of the trained distribution.
inline Trainer::PolicyFn ownedStochasticPolicy(const rl::GaussianActor& actor, const float* params, size_t count) {
  auto genome = std::make_shared<std::vector<float>>(params, params + count);
  auto policy = std::make_shared<rl::GaussianPolicy>(actor);
  return [genome, policy](int, const double* obs, double* a, Rng& rng) { policy->act(genome->data(), obs, a, rng); };
}

// "unknown policy 'x' for ALGO: choose one of ..."
[[noreturn]] void unknownPolicy(const std::string& which, const std::string& algo, const char* choices);

}  // namespace cemsac::algo
