#include "cemsac/algo/cem_td3_trainer.hpp"

#include <cmath>

#include "cemsac/algo/policies.hpp"
#include "cemsac/util/binary_io.hpp"

namespace cemsac::algo {

CemTd3Trainer::CemTd3Trainer(const TrainerConfig& config, Env& env)
    : Trainer(config, env),
      td3_([&] {
        Rng init = Rng::stream(config_.seed, "init");
        return std::make_unique<rl::Td3>(spec_.obs_dim, rl::ActionBox{spec_.action_low, spec_.action_high},
                                         config_.td3Config(), init);
      }()),
      policy_(td3_->actor(), nullptr, config_.gemmConfig()),
      cem_(std::make_unique<es::SepCem>(config_.cemConfig(), td3_->actorParameters(), td3_->actorParamCount())),
      batch_(static_cast<int>(config_.batch_size), spec_.obs_dim, spec_.act_dim) {}

GenerationStats CemTd3Trainer::runGeneration() {
  GenerationStats stats = beginStats();
  const int n = static_cast<int>(config_.population);
  std::vector<std::vector<float>> genomes = cem_->ask(cem_rng_, n);
  const bool elite_last = config_.elitism && cem_->hasElite();

  // the first N/2 learn from the buffer: critic updates, then actor updates, per individual
  const bool learn =
      totalSteps() >= config_.td3_start_steps && actor_steps_ > 0 && replay_->size() >= config_.learning_starts;
  if (learn) {
    progress("rl_train");
    const int64_t critic_steps = 2 * actor_steps_ / n;
    for (int i = 0; i < n / 2; ++i) {
      checkStop();
      ScopedTimer t(updateTime());
      td3_->setActorParameters(genomes[i].data());
      td3_->resetActorOptimizer();
      for (int64_t k = 0; k < critic_steps; ++k) {
        replay_->sample(sample_rng_, static_cast<int>(config_.batch_size), batch_);
        lastUpdate().critic_loss = td3_->updateCritic(batch_.view(), update_rng_).critic_loss;
        addUpdates(1);
      }
      for (int64_t k = 0; k < actor_steps_; ++k) {
        replay_->sample(sample_rng_, static_cast<int>(config_.batch_size), batch_);
        lastUpdate().actor_loss = td3_->updateActor(batch_.view()).actor_loss;
        addUpdates(1);
      }
      genomes[i].assign(td3_->actorParameters(), td3_->actorParameters() + td3_->actorParamCount());
    }
  }

  // all N are evaluated: counted and stored
  progress("cem_eval");
  EpisodeOptions o;
  o.kind = "cem";
  const std::vector<EpisodeResult> results = runEpisodes(deterministicPolicies(policy_, genomes), o);
  std::vector<double> fitness;
  actor_steps_ = 0;
  for (int i = 0; i < n; ++i) {
    fitness.push_back(results[i].ret);
    actor_steps_ += results[i].length;
    const char* origin = (learn && i < n / 2) ? "rl" : (elite_last && i == n - 1 ? "elite" : "cem");
    reportFitness(i, origin, results[i].ret, results[i].length);
  }
  cem_->tell(genomes, fitness);

  endCemGeneration(stats, *cem_, [this](const float* genome) { return deterministicPolicy(policy_, genome); });
  return stats;
}

void CemTd3Trainer::saveState(std::ostream& os) const {
  util::io::writeHeader(os, "CEMTD3", 1);
  util::io::writePod(os, actor_steps_);
  td3_->save(os);
  cem_->save(os);
}

void CemTd3Trainer::loadState(std::istream& is) {
  util::io::readHeader(is, "CEMTD3", 1, "CEM-TD3 checkpoint");
  actor_steps_ = util::io::readPod<int64_t>(is, "CEM-TD3 actor steps");
  td3_->load(is);
  cem_->load(is);
}

Trainer::PolicyFn CemTd3Trainer::evaluationPolicy(const std::string& which) const {
  if (which == "mean") {
    const std::vector<float> mean = cem_->meanGenome();
    return ownedPolicy<rl::DeterministicPolicy>(td3_->actor(), mean.data(), mean.size());
  }
  if (which == "elite" && cem_->hasElite()) {
    return ownedPolicy<rl::DeterministicPolicy>(td3_->actor(), cem_->elite().data(), cem_->elite().size());
  }
  if (which == "actor") {
    return ownedPolicy<rl::DeterministicPolicy>(td3_->actor(), td3_->actorParameters(), td3_->actorParamCount());
  }
  unknownPolicy(which, config_.algo, "mean, elite (after the first generation), actor");
}

Algorithm cemTd3Algorithm() {
  Algorithm a("cem_td3", "CEM-TD3");
  a.set_defaults = [](Profile profile, TrainerConfig& c) {
    setCemRlDefaults(profile, c);
    c.batch_size = rl::Td3Config{}.batch_size;  // TD3's minibatch (100)
  };
  a.check = requireFinishedGenerations;
  a.make = trainerOf<CemTd3Trainer>;
  return a;
}

}  // namespace cemsac::algo
