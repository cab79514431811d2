#include "cemsac/algo/sac_trainer.hpp"

#include "cemsac/algo/policies.hpp"
#include "cemsac/util/binary_io.hpp"

namespace cemsac::algo {

SacTrainer::SacTrainer(const TrainerConfig& config, Env& env)
    : Trainer(config, env),
      sac_([&] {
        Rng init = Rng::stream(config_.seed, "init");
        return std::make_unique<rl::Sac>(spec_.obs_dim, rl::ActionBox{spec_.action_low, spec_.action_high},
                                         config_.sacConfig(), init);
      }()),
      policy_(sac_->actor(), nullptr, config_.gemmConfig()),
      updater_(config_, spec_.obs_dim, spec_.act_dim) {}

void SacTrainer::runUpdates() {
  addUpdates(updater_.afterStep(*sac_, *replay_, totalSteps(), sample_rng_, update_rng_, lastUpdate(), updateTime()));
}

GenerationStats SacTrainer::runGeneration() {
  GenerationStats stats = beginStats();
  if (warmupPending()) runWarmup();
  updater_.atGenerationStart(totalSteps());
  const float* live = sac_->actorParameters();
  rl::GaussianPolicy* p = &policy_;
  const PolicyFn train = [p, live](int, const double* obs, double* a, Rng& rng) { p->act(live, obs, a, rng); };
  EpisodeOptions o;
  o.kind = "train";
  o.after_step = [this] { runUpdates(); };
  // The next multiple of eval_every past the steps so far: points stay anchored to k * eval_every
  // (the episode in progress still finishes first), the overshoot of one point does not shift
  // the next. eval_every = 0: one training episode per point.
  const int64_t every = config_.eval_every;
  const int64_t target = every > 0 ? (totalSteps() / every + 1) * every : totalSteps() + 1;
  int index = 0;
  progress("train");
  while (totalSteps() < target && !done()) {
    const EpisodeResult r = runEpisode(train, o);
    reportFitness(index++, "rl", r.ret, r.length);
    progress("train");
  }
  const PolicyFn det = [p, live](int, const double* obs, double* a, Rng&) { p->actDeterministic(live, obs, a); };
  const CurvePoint c = evaluate(det);
  finishGeneration(stats, &c);
  return stats;
}

void SacTrainer::saveState(std::ostream& os) const {
  util::io::writeHeader(os, "SACTRN", 1);
  sac_->save(os);
}

void SacTrainer::loadState(std::istream& is) {
  util::io::readHeader(is, "SACTRN", 1, "SAC trainer checkpoint");
  sac_->load(is);
}

Trainer::PolicyFn SacTrainer::evaluationPolicy(const std::string& which) const {
  if (which == "actor" || which == "mean") {
    return ownedPolicy<rl::GaussianPolicy>(sac_->actor(), sac_->actorParameters(), sac_->actorParamCount());
  }
  if (which == "actor_stochastic") {
    return ownedStochasticPolicy(sac_->actor(), sac_->actorParameters(), sac_->actorParamCount());
  }
  unknownPolicy(which, config_.algo,
                "actor (SAC has no population; mean is accepted as a synonym), actor_stochastic (sampled actions)");
}

Algorithm sacAlgorithm() {
  Algorithm a("sac", "SAC");
  a.uses_population = false;
  a.default_policy = "actor";
  // Tianshou's mujoco_sac: 10k random steps first (not counted), one update per step,
  // evaluation every 5000 steps
  a.set_defaults = [](Profile profile, TrainerConfig& c) {
    c.alpha = profile == Profile::kReferenceCode ? 0.2 : 0.05;
    c.warmup_steps = 10000;
    c.updates_per_step = 1;
    c.updates_per_step_late = 1;
    c.late_trigger = LateTrigger::kNever;
    c.eval_every = 5000;
    c.elitism = false;
  };
  a.check = requireReluNetworks;
  a.make = trainerOf<SacTrainer>;
  return a;
}

}  // namespace cemsac::algo
