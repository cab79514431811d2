// A tiny task with a known optimal return, behind the same Env interface as the real ones, so
// that trainer logic (step accounting, stop rules, selection, resume, recovery from a dying
// env) is tested in milliseconds.
//
// Each step shows a target sign s in {-1, +1} in obs[0] (the other observation entries are
// distractor noise in [-1, 1]); the reward is 1 - mean_j |a_j / h_j - s| / 2, in [0, 1], where
// h is the box half-width, so the optimal policy a_j = h_j s earns exactly 1 per step and
// `episode_length` per episode (truncated there). An action whose mean error exceeds
// `terminate_error` terminates the episode (reward still paid), so terminations happen too.
// Everything is a pure function of the reset seed and the actions.
#pragma once

#include <functional>
#include <vector>

#include <mujoco_env_server/rng.hpp>

#include "cemsac/algo/env.hpp"

namespace cemsac::algo {

struct FakeEnvConfig {
  int obs_dim = 3;            // >= 1
  int act_dim = 2;            // >= 1
  double bound = 1.0;         // action box [-bound, bound]^act_dim
  int episode_length = 20;    // time limit (truncation), >= 1
  double terminate_error = 1.5;  // > 2 disables termination
  int num_slots = 1;
};

class FakeEnv : public Env {
 public:
  explicit FakeEnv(const FakeEnvConfig& config = FakeEnvConfig());

  const EnvSpec& spec() const override { return spec_; }
  void reset(int slot, uint64_t seed, double* obs) override;
  StepOutcome step(int slot, const double* action, double* obs) override;
  bool waitUntilAvailable(double timeout_seconds) override;

  double optimalReturn() const { return config_.episode_length; }
  // Test hooks: the env "dies" (throws EnvUnavailable) on the given 1-based global step call,
  // and comes back after `outage_waits` calls to waitUntilAvailable (never if negative).
  void failAtStepCall(long call, int outage_waits = 0);
  long stepCalls() const { return step_calls_; }
  long resetCalls() const { return reset_calls_; }

 private:
  struct Slot {
    Rng rng{0};
    double target = 1.0;
    int t = 0;
    bool running = false;
  };
  void observe(Slot& s, double* obs);

  FakeEnvConfig config_;
  EnvSpec spec_;
  std::vector<Slot> slots_;
  long step_calls_ = 0, reset_calls_ = 0;
  long fail_at_ = -1;
  int outage_waits_ = 0;
  bool down_ = false;
};

}  // namespace cemsac::algo
