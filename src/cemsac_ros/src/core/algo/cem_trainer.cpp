#include "cemsac/algo/cem_trainer.hpp"

#include <cmath>

#include "cemsac/algo/policies.hpp"
#include "cemsac/util/binary_io.hpp"

namespace cemsac::algo {
CemTrainer::CemTrainer(const TrainerConfig& config, Env& env)
    : Trainer(config, env),
      actor_(spec_.obs_dim, rl::ActionBox{spec_.action_low, spec_.action_high}, config_.hidden,
             config_.actorActivation()),
      policy_(actor_, nullptr, config_.gemmConfig()) {
  std::vector<float> mean0(actor_.paramCount());
  Rng init = Rng::stream(config_.seed, "init");
  actor_.initialize(mean0.data(), nn::Init::kTorchDefault, init);
  cem_ = std::make_unique<es::SepCem>(config_.cemConfig(), mean0);
}

GenerationStats CemTrainer::runGeneration() {
  GenerationStats stats = beginStats();
  progress("cem_eval");
  const std::vector<std::vector<float>> genomes = cem_->ask(cem_rng_, static_cast<int>(config_.population));
  const bool elite_last = config_.elitism && cem_->hasElite();
  EpisodeOptions o;
  o.kind = "cem";
  o.store = false;
  const std::vector<EpisodeResult> results = runEpisodes(deterministicPolicies(policy_, genomes), o);
  std::vector<double> fitness;
  for (size_t i = 0; i < results.size(); ++i) {
    fitness.push_back(results[i].ret);
    reportFitness(static_cast<int>(i), elite_last && i + 1 == results.size() ? "elite" : "cem", results[i].ret,
                  results[i].length);
  }
  cem_->tell(genomes, fitness);
  endCemGeneration(stats, *cem_, [this](const float* genome) { return deterministicPolicy(policy_, genome); });
  return stats;
}

void CemTrainer::saveState(std::ostream& os) const {
  util::io::writeHeader(os, "CEMTRN", 1);
  cem_->save(os);
}

void CemTrainer::loadState(std::istream& is) {
  util::io::readHeader(is, "CEMTRN", 1, "CEM trainer checkpoint");
  cem_->load(is);
}

Trainer::PolicyFn CemTrainer::evaluationPolicy(const std::string& which) const {
  if (which == "mean") {
    const std::vector<float> mean = cem_->meanGenome();
    return ownedPolicy<rl::DeterministicPolicy>(actor_, mean.data(), mean.size());
  }
  if (which == "elite" && cem_->hasElite()) {
    return ownedPolicy<rl::DeterministicPolicy>(actor_, cem_->elite().data(), cem_->elite().size());
  }
  unknownPolicy(which, config_.algo, "mean, elite (after the first generation)");
}

Algorithm cemAlgorithm() {
  Algorithm a("cem", "CEM");
  a.uses_replay = false;
  a.set_defaults = setCemRlDefaults;
  a.check = requireFinishedGenerations;
  a.make = trainerOf<CemTrainer>;
  return a;
}

}  // namespace cemsac::algo
