#include "cemsac/algo/cem_sac_trainer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cemsac/algo/policies.hpp"
#include "cemsac/util/binary_io.hpp"

namespace cemsac::algo {
namespace {

rl::ActionBox boxOf(const EnvSpec& s) { return rl::ActionBox{s.action_low, s.action_high}; }

// The SAC agent, its actor initialised from the run's "init" stream (the CEM mean starts there).
std::unique_ptr<rl::Sac> makeSac(const TrainerConfig& c, const EnvSpec& s) {
  Rng init = Rng::stream(c.seed, "init");
  return std::make_unique<rl::Sac>(s.obs_dim, boxOf(s), c.sacConfig(), init);
}

}  // namespace

CemSacTrainer::CemSacTrainer(const TrainerConfig& config, Env& env)
    : Trainer(config, env),
      box_(boxOf(spec_)),
      sac_(makeSac(config_, spec_)),
      cem_(std::make_unique<es::SepCem>(config_.cemConfig(), sac_->actorParameters(), sac_->actorParamCount())),
      policy_(sac_->actor(), nullptr, config_.gemmConfig()),
      updater_(config_, spec_.obs_dim, spec_.act_dim) {}

int CemSacTrainer::updatesPerStep() const { return updater_.updatesPerStep(totalSteps(), *replay_); }

void CemSacTrainer::sacUpdates() {
  addUpdates(updater_.afterStep(*sac_, *replay_, totalSteps(), sample_rng_, update_rng_, lastUpdate(), updateTime()));
}

Trainer::PolicyFn CemSacTrainer::actingPolicy(const float* params, bool stochastic) {
  rl::GaussianPolicy* p = &policy_;
  if (stochastic) {
    return [p, params](int, const double* obs, double* action, Rng& rng) { p->act(params, obs, action, rng); };
  }
  return [p, params](int, const double* obs, double* action, Rng&) { p->actDeterministic(params, obs, action); };
}

double CemSacTrainer::trainClone(std::vector<float>& genome, double f_cem, int& score_length, bool& trained) {
  sac_->setActorParameters(genome.data());
  sac_->resetActorOptimizer();
  // the training episode acts with the live parameters, which every update changes in place
  const float* live = sac_->actorParameters();
  const PolicyFn train = actingPolicy(live, true);
  const PolicyFn score = actingPolicy(live, config_.cem_eval_stochastic);
  EpisodeOptions train_opts;
  train_opts.kind = "rl_train";
  train_opts.after_step = [this] { sacUpdates(); };
  EpisodeOptions score_opts;
  score_opts.kind = "rl_score";

  double f_rl = f_cem;
  int64_t trained_steps = 0;
  int episodes = 0;
  trained = false;
  const bool blocks = config_.stop_rule == StopRule::kBlocks;
  while (!budgetCutsGeneration()) {
    progress("rl_train");
    const int block = blocks ? static_cast<int>(config_.block_episodes) : 1;
    for (int b = 0; b < block && !budgetCutsGeneration(); ++b) {
      trained_steps += runEpisode(train, train_opts).length;
      ++episodes;
      trained = true;
    }
    if (budgetCutsGeneration() && !trained) break;
    const EpisodeResult r = runEpisode(score, score_opts);
    f_rl = r.ret;
    score_length = r.length;
    if (blocks) {
      if (f_rl >= config_.block_factor * f_cem || trained_steps >= config_.actor_step_budget) break;
    } else {
      if (f_rl > f_cem || trained_steps >= config_.actor_step_budget) break;
      if (config_.max_training_episodes > 0 && episodes >= config_.max_training_episodes) break;
    }
  }
  genome.assign(live, live + sac_->actorParamCount());
  return f_rl;
}

GenerationStats CemSacTrainer::runGeneration() {
  GenerationStats stats = beginStats();
  if (warmupPending()) runWarmup();
  updater_.atGenerationStart(totalSteps());
  const int half = static_cast<int>(config_.population / 2);

  // 1. sample N/2 actors and evaluate them (f_CEM), stored and counted
  progress("cem_eval");
  std::vector<std::vector<float>> genomes = cem_->ask(cem_rng_, half);
  const bool elite_last = config_.elitism && cem_->hasElite();
  std::vector<PolicyFn> policies;
  for (const auto& g : genomes) policies.push_back(actingPolicy(g.data(), config_.cem_eval_stochastic));
  EpisodeOptions cem_opts;
  cem_opts.kind = "cem";
  const std::vector<EpisodeResult> cem_results = runEpisodes(policies, cem_opts);
  std::vector<double> fitness;
  for (int i = 0; i < half; ++i) {
    fitness.push_back(cem_results[i].ret);
    reportFitness(i, elite_last && i == half - 1 ? "elite" : "cem", cem_results[i].ret, cem_results[i].length);
  }

  // 2. clone and train each (f_RL), until the stop rule fires or the budget is used
  std::vector<std::vector<float>> merged = genomes;
  for (int i = 0; i < half && !budgetCutsGeneration(); ++i) {
    std::vector<float> clone = genomes[i];
    int length = 0;
    bool trained = false;
    const double f_rl = trainClone(clone, fitness[i], length, trained);
    if (!trained) break;
    merged.push_back(std::move(clone));
    fitness.push_back(f_rl);
    reportFitness(half + i, "rl", f_rl, length);
  }

  // 3. the top N/2 of the merged population update the distribution
  cem_->tell(merged, fitness);
  last_population_ = std::move(merged);
  last_fitness_ = std::move(fitness);

  // 4. the mean actor: the learning-curve point (not counted, not stored)
  endCemGeneration(stats, *cem_, [this](const float* genome) { return actingPolicy(genome, false); });
  return stats;
}

void CemSacTrainer::saveState(std::ostream& os) const {
  util::io::writeHeader(os, "CEMSAC", 1);
  sac_->save(os);
  cem_->save(os);
}

void CemSacTrainer::loadState(std::istream& is) {
  util::io::readHeader(is, "CEMSAC", 1, "CEM-SAC checkpoint");
  sac_->load(is);
  cem_->load(is);
}

Trainer::PolicyFn CemSacTrainer::evaluationPolicy(const std::string& which) const {
  if (which == "mean") {
    const std::vector<float> mean = cem_->meanGenome();
    return ownedPolicy<rl::GaussianPolicy>(sac_->actor(), mean.data(), mean.size());
  }
  if (which == "elite" && cem_->hasElite()) {
    return ownedPolicy<rl::GaussianPolicy>(sac_->actor(), cem_->elite().data(), cem_->elite().size());
  }
  if (which == "actor")
    return ownedPolicy<rl::GaussianPolicy>(sac_->actor(), sac_->actorParameters(), sac_->actorParamCount());
  if (which == "mean_stochastic") {
    const std::vector<float> mean = cem_->meanGenome();
    return ownedStochasticPolicy(sac_->actor(), mean.data(), mean.size());
  }
  if (which == "actor_stochastic")
    return ownedStochasticPolicy(sac_->actor(), sac_->actorParameters(), sac_->actorParamCount());
  unknownPolicy(which, config_.algo,
                "mean, elite (after the first generation), actor, mean_stochastic, actor_stochastic (sampled actions)");
}

Algorithm cemSacAlgorithm() {
  Algorithm a("cem_sac", "CEM-SAC");
  a.set_defaults = [](Profile profile, TrainerConfig& c) {
    const bool code = profile == Profile::kReferenceCode;
    if (code) useCemRlCodeCem(c);
    c.alpha = code ? 0.2 : 0.05;
    c.elitism = !code;
    if (code) {
      c.warmup_steps = 10000;
      c.warmup_counted = false;
      c.updates_per_step = 1;
      c.updates_per_step_late = 2;
      // `if env_step >= 0.1 * max_step` at the top of each generation (esrl_trainer_v3.py): 100k
      // for 1e6 steps, 10k for a 100k-step run
      c.late_trigger = LateTrigger::kBudgetFraction;
      c.late_trigger_value = 0.1;
      c.budget_rule = BudgetRule::kFinishGeneration;
      c.stop_rule = StopRule::kBlocks;
      c.max_training_episodes = 0;
      c.cem_eval_stochastic = true;
      c.max_generations = 200;
    }
  };
  a.check = [](const TrainerConfig& c) {
    if (c.population % 2 != 0) {
      throw std::invalid_argument("parameter 'population' = " + std::to_string(c.population) +
                                  " must be even for cem_sac (N/2 CEM samples and N/2 trained clones)");
    }
    requireReluNetworks(c);
  };
  a.make = trainerOf<CemSacTrainer>;
  return a;
}

}  // namespace cemsac::algo
