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

#include <cemsac_common/rng.hpp>

#include "cemsac/env/env.hpp"

namespace cemsac::algo {

struct FakeEnvConfig {
  int obs_dim = 3;               // >= 1
  int act_dim = 2;               // >= 1
  double bound = 1.0;            // action box [-bound, bound]^act_dim
  int episode_length = 20;       // time limit (truncation), >= 1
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
  // Test hooks: the env "dies" (throws EnvUnavailable) on the given 1-based global step call
  // and stays down for `outage_seconds` of simulated time (forever if negative). Each
  // waitUntilAvailable(timeout) spends up to `timeout` of it, as a real wait would: it returns
  // true (the env is back) when the rest of the outage fits in the timeout, else false and the
  // env stays down for what is left.
  void failAtStepCall(long call, double outage_seconds = 0);
  // The given 1-based global step call diverges, as a MuJoCo env reports it: reward 0,
  // truncated with a "diverged: ..." message, and the next observation that of a fresh reset
  // state (MuJoCo resets the data itself), so the transition means nothing.
  void divergeAtStepCall(long call) { diverge_at_ = call; }
  // The observation and action of the diverged step (empty before it happened).
  const std::vector<double>& divergedObservation() const { return diverged_obs_; }
  const std::vector<double>& divergedAction() const { return diverged_action_; }
  long stepCalls() const { return step_calls_; }
  long resetCalls() const { return reset_calls_; }

 private:
  struct Slot {
    Rng rng{0};
    double target = 1.0;
    std::vector<double> last_obs;  // what the slot shows now
    int t = 0;
    bool running = false;
  };
  void observe(Slot& s, double* obs);

  FakeEnvConfig config_;
  EnvSpec spec_;
  std::vector<Slot> slots_;
  long step_calls_ = 0, reset_calls_ = 0;
  long fail_at_ = -1;
  long diverge_at_ = -1;
  std::vector<double> diverged_obs_, diverged_action_;
  double outage_left_ = 0;  // simulated seconds until the env is back; < 0: never
  bool down_ = false;
};

}  // namespace cemsac::algo
