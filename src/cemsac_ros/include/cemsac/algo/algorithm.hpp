// The algorithm registry: every algorithm a run can name (`algo:` of a TrainerConfig) is one
// `Algorithm` record, holding its name, its departures from TrainerConfig's initialisers per
// profile, its own configuration checks and the factory of its trainer. Nothing else in the core
// lists the algorithms: TrainerConfig::defaults(), validate(), algos(), makeTrainer(), the memory
// estimate, `cemsac_trainer --list-algorithms` (which regenerate_configs.sh and the sweep tools
// read) and the policy a replay picks all ask the registry.
//
// Adding an algorithm (docs/extending.md, "An algorithm"): its trainer with a function returning
// its record beside it, and one line in builtinAlgorithms() (src/core/algo/algorithm.cpp). A
// test or a tool may add one of its own with registerAlgorithm() (test/algo/test_algorithm.cpp).
//
// The registry is filled once (the shipped algorithms, on first use); registerAlgorithm() must
// run before any configuration naming the new algorithm is built, from one thread (a test's body,
// a tool's main): the registry takes no lock, since nothing reads it on a hot path.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cemsac/algo/config.hpp"

namespace cemsac::algo {

class Env;
class Trainer;

struct Algorithm {
  Algorithm(std::string name_, std::string title_) : name(std::move(name_)), title(std::move(title_)) {}

  // the value of `algo:` (parameters, bags, checkpoints, run ids): lower case, digits, '_'
  std::string name;
  // what --print-defaults and the docs call it ("CEM-SAC")
  std::string title;
  // keeps a replay buffer: the trainer allocates one (the memory estimate counts it) and its
  // checkpoints carry one
  bool uses_replay = true;
  // samples a CEM population (the memory estimate counts population + 2 actors)
  bool uses_population = true;
  // the evaluationPolicy() a replay or a video uses when none is named
  std::string default_policy = "mean";
  // Its defaults: what differs, for this algorithm and profile, from TrainerConfig's
  // initialisers (the `paper` values shared by all). c arrives with algo and profile set.
  void (*set_defaults)(Profile profile, TrainerConfig& c) = nullptr;
  // Its cross-field checks, after every field is in range; throws std::invalid_argument naming
  // the parameter and the fix (the wording of TrainerConfig::validate()). May be null.
  void (*check)(const TrainerConfig& c) = nullptr;
  // Its trainer over env; c is validated.
  std::unique_ptr<Trainer> (*make)(const TrainerConfig& c, Env& env) = nullptr;
};

// The factory of a trainer class whose constructor is (config, env): `a.make = trainerOf<MyTrainer>;`.
template <class T>
std::unique_ptr<Trainer> trainerOf(const TrainerConfig& c, Env& env) {
  return std::make_unique<T>(c, env);
}

// Adds an algorithm; throws std::invalid_argument on a name that is taken or not a plain
// identifier, or on a record without set_defaults or make.
void registerAlgorithm(const Algorithm& algorithm);
// The record of `name`; throws std::invalid_argument "unknown algo 'x': valid algos are a, b, ..."
// (check_launch_args and the sweep tools read that wording).
const Algorithm& findAlgorithm(const std::string& name);
// The names, shipped ones first in builtinAlgorithms()' order, then registered ones.
const std::vector<std::string>& algorithmNames();

// --- checks and defaults that several algorithms share (their records call them)

// SAC's actor and critics are the paper's (Tianshou's) ReLU networks: actor_activation and
// critic_activation must be relu.
void requireReluNetworks(const TrainerConfig& c);
// CEM-RL's rule: a started generation always finishes (budget_rule: finish_generation).
void requireFinishedGenerations(const TrainerConfig& c);
// The published codes' CEM (CEM-RL's ES.py sepCEM.tell, and the CEM-SAC authors' copy of it in
// esrl/ES.py): cov = 1/Ne * w @ (z * z) + damp, damp decayed first. For the reference_code
// profile of every CEM-based algorithm.
void useCemRlCodeCem(TrainerConfig& c);
// CEM-RL's setup, which CEM and CEM-TD3 share in both profiles: its networks (tanh actor, leaky
// ReLU critics, models.py), finished generations, no elitism, and under reference_code its CEM
// (above) and a learning-curve point every 5000 counted steps.
void setCemRlDefaults(Profile profile, TrainerConfig& c);

}  // namespace cemsac::algo
