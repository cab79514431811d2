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
      policy_(sac_->actor()),
      updater_(config_, spec_.obs_dim, spec_.act_dim) {}

void SacTrainer::runUpdates() {
  updates_ +=
      updater_.afterStep(*sac_, *replay_, total_steps_, sample_rng_, update_rng_, last_update_, timing_.updates);
}

StepStats SacTrainer::step() {
  StepStats stats = beginStats();
  if (warmupPending()) runWarmup();
  updater_.atGenerationStart(total_steps_);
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
  const int64_t target = every > 0 ? (total_steps_ / every + 1) * every : total_steps_ + 1;
  int index = 0;
  progress("train");
  while (total_steps_ < target && !done()) {
    const EpisodeResult r = runEpisode(train, o);
    reportFitness(index++, "rl", r.ret, r.length);
    progress("train");
  }
  const PolicyFn det = [p, live](int, const double* obs, double* a, Rng&) { p->actDeterministic(live, obs, a); };
  const CurvePoint c = evaluate(det);
  ++generation_;
  finishStats(stats, &c);
  return stats;
}

void SacTrainer::saveState(std::ostream& os) const {
  io::writeHeader(os, "SACTRN", 1);
  sac_->save(os);
}

void SacTrainer::loadState(std::istream& is) {
  io::readHeader(is, "SACTRN", 1, "SAC trainer checkpoint");
  sac_->load(is);
}

Trainer::PolicyFn SacTrainer::evaluationPolicy(const std::string& which) const {
  if (which == "actor" || which == "mean") {
    return ownedPolicy<rl::GaussianPolicy>(sac_->actor(), sac_->actorParameters(), sac_->actorParamCount());
  }
  if (which == "actor_stochastic") {
    return ownedStochasticPolicy(sac_->actor(), sac_->actorParameters(), sac_->actorParamCount());
  }
  unknownPolicy(which, toString(config_.algo),
                "actor (SAC has no population; mean is accepted as a synonym), actor_stochastic (sampled actions)");
}

}  // namespace cemsac::algo
