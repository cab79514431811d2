#include "cemsac/env/fake_env.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cemsac::algo {

FakeEnv::FakeEnv(const FakeEnvConfig& config) : config_(config) {
  if (config.obs_dim < 1 || config.act_dim < 1 || config.episode_length < 1 || config.num_slots < 1 ||
      !(config.bound > 0)) {
    throw std::invalid_argument(
        "FakeEnvConfig: obs_dim, act_dim, episode_length and num_slots must be >= 1 and "
        "bound > 0");
  }
  spec_.env_id = "Fake-v0";
  spec_.obs_dim = config.obs_dim;
  spec_.act_dim = config.act_dim;
  spec_.action_low.assign(config.act_dim, -config.bound);
  spec_.action_high.assign(config.act_dim, config.bound);
  spec_.max_episode_steps = config.episode_length;
  spec_.dt = 0.01;
  spec_.num_slots = config.num_slots;
  slots_.resize(config.num_slots);
}

void FakeEnv::observe(Slot& s, double* obs) {
  s.target = s.rng.uniform() < 0.5 ? -1.0 : 1.0;
  obs[0] = s.target;
  for (int i = 1; i < config_.obs_dim; ++i) obs[i] = s.rng.uniform(-1.0, 1.0);
  s.last_obs.assign(obs, obs + config_.obs_dim);
}

void FakeEnv::reset(int slot, uint64_t seed, double* obs) {
  if (down_) throw EnvUnavailable("fake env is down");
  ++reset_calls_;
  Slot& s = slots_.at(slot);
  s.rng = Rng::stream(seed, "fake_env");
  s.t = 0;
  s.running = true;
  observe(s, obs);
}

StepOutcome FakeEnv::step(int slot, const double* action, double* obs) {
  if (down_) throw EnvUnavailable("fake env is down");
  if (++step_calls_ == fail_at_) {
    down_ = true;
    throw EnvUnavailable("fake env died at step call " + std::to_string(fail_at_));
  }
  Slot& s = slots_.at(slot);
  if (!s.running) throw std::runtime_error("FakeEnv: step on slot " + std::to_string(slot) + " without a reset");
  double err = 0.0;
  for (int j = 0; j < config_.act_dim; ++j) {
    // a trainer must keep its actions finite and inside the box: catch it here
    if (!std::isfinite(action[j]) || std::abs(action[j]) > config_.bound * (1 + 1e-9)) {
      throw std::runtime_error("FakeEnv: action[" + std::to_string(j) + "] = " + std::to_string(action[j]) +
                               " is outside the box [-" + std::to_string(config_.bound) + ", " +
                               std::to_string(config_.bound) + "]");
    }
    err += std::abs(action[j] / config_.bound - s.target);
  }
  err /= config_.act_dim;
  StepOutcome out;
  if (step_calls_ == diverge_at_) {
    diverged_obs_ = s.last_obs;
    diverged_action_.assign(action, action + config_.act_dim);
    ++s.t;
    out.reward = 0.0;
    out.truncated = true;
    out.message = "diverged: fake divergence at step call " + std::to_string(diverge_at_) + "; the state was reset";
    s.running = false;
    // the observation of an unrelated fresh state, as after MuJoCo's own reset
    Rng fresh = Rng::stream(static_cast<uint64_t>(diverge_at_), "fake_env_diverged");
    std::swap(s.rng, fresh);
    observe(s, obs);
    std::swap(s.rng, fresh);
    return out;
  }
  out.reward = 1.0 - err / 2.0;
  ++s.t;
  out.terminated = err > config_.terminate_error;
  out.truncated = !out.terminated && s.t >= config_.episode_length;
  if (out.terminated || out.truncated) s.running = false;
  observe(s, obs);
  return out;
}

bool FakeEnv::waitUntilAvailable(double timeout_seconds) {
  if (!down_) return true;
  if (outage_left_ < 0) return false;
  if (outage_left_ > timeout_seconds) {
    outage_left_ -= timeout_seconds;  // this wait timed out; the outage goes on
    return false;
  }
  outage_left_ = 0;
  down_ = false;
  return true;
}

void FakeEnv::failAtStepCall(long call, double outage_seconds) {
  fail_at_ = call;
  outage_left_ = outage_seconds;
}

}  // namespace cemsac::algo
