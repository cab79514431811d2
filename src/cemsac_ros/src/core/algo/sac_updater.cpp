#include "cemsac/algo/sac_updater.hpp"

namespace cemsac::algo {

SacUpdater::SacUpdater(const TrainerConfig& config, int obs_dim, int act_dim)
    : config_(config), batch_(static_cast<int>(config.batch_size), obs_dim, act_dim) {}

void SacUpdater::atGenerationStart(int64_t counted_steps) {
  late_since_generation_start_ =
      late_since_generation_start_ ||
      static_cast<double>(counted_steps) >= config_.late_trigger_value * static_cast<double>(config_.budget);
}

int SacUpdater::updatesPerStep(int64_t counted_steps, const rl::ReplayBuffer& replay) const {
  bool late = false;
  if (config_.late_trigger == LateTrigger::kBufferFraction) {
    late = static_cast<double>(replay.size()) >= config_.late_trigger_value * static_cast<double>(replay.capacity());
  } else if (config_.late_trigger == LateTrigger::kCountedSteps) {
    late = static_cast<double>(counted_steps) >= config_.late_trigger_value;
  } else if (config_.late_trigger == LateTrigger::kBudgetFraction) {
    late = late_since_generation_start_;
  }
  return static_cast<int>(late ? config_.updates_per_step_late : config_.updates_per_step);
}

int SacUpdater::updatesDue(int64_t counted_steps, const rl::ReplayBuffer& replay) const {
  if (replay.size() < config_.learning_starts) return 0;
  return updatesPerStep(counted_steps, replay);
}

int SacUpdater::afterStep(rl::Sac& sac, const rl::ReplayBuffer& replay, int64_t counted_steps, Rng& sample_rng,
                          Rng& update_rng, UpdateStats& last, double& seconds) {
  const int n = updatesDue(counted_steps, replay);
  if (n == 0) return 0;
  ScopedTimer t(seconds);
  for (int u = 0; u < n; ++u) {
    replay.sample(sample_rng, static_cast<int>(config_.batch_size), batch_);
    const rl::SacUpdateStats s = sac.update(batch_.view(), update_rng);
    last = {s.critic_loss, s.actor_loss, s.alpha, s.entropy};
  }
  return n;
}

}  // namespace cemsac::algo
