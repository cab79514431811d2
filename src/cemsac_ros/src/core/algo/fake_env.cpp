#include "cemsac/algo/fake_env.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cemsac::algo {

FakeEnv::FakeEnv(const FakeEnvConfig& config) : config_(config) {
  if (config.obs_dim < 1 || config.act_dim < 1 || config.episode_length < 1 || config.num_slots < 1 ||
      !(config.bound > 0)) {
    throw std::invalid_argument("FakeEnvConfig: obs_dim, act_dim, episode_length and num_slots must be >= 1 and "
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
  out.reward = 1.0 - err / 2.0;
  ++s.t;
  out.terminated = err > config_.terminate_error;
  out.truncated = !out.terminated && s.t >= config_.episode_length;
  if (out.terminated || out.truncated) s.running = false;
  observe(s, obs);
  return out;
}

bool FakeEnv::waitUntilAvailable(double) {
  if (!down_) return true;
  if (outage_waits_ < 0) return false;
  if (outage_waits_-- == 0) {
    down_ = false;
    return true;
  }
  return waitUntilAvailable(0);
}

void FakeEnv::failAtStepCall(long call, int outage_waits) {
  fail_at_ = call;
  outage_waits_ = outage_waits;
}

}  // namespace cemsac::algo
