// The environment as the trainers see it: a task with several slots that can be reset with an
// explicit seed and stepped one slot at a time or as a batch.
//
// Three implementations: RosEnv (the env server's services, in the node), MujocoEnv (the same
// tasks in-process, for benchmarks and tests) and FakeEnv (a tiny task with a known optimal
// return, for fast tests). The trainers never include ROS.
//
// Every episode a trainer runs starts with reset(slot, seed) with a seed drawn from the
// trainer's own stream, so an episode's outcome depends only on the seed, the policy and its
// action noise, not on which slot ran it: batched and one-by-one evaluation give the same run.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace cemsac::algo {

struct EnvSpec {
  std::string env_id;
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<double> action_low, action_high;
  int max_episode_steps = 1000;
  double dt = 0.0;
  int num_slots = 1;
  std::string contact_forces = "benchmark";
};

// The outcome of one env step of one slot.
struct StepOutcome {
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  std::string message;  // empty, or why the episode was truncated abnormally ("diverged: ...")

  // The simulation diverged (a truncation with a reason): the env has reset its state, so the
  // reward and the next observation belong to no real transition. The trainer counts the step
  // but does not store it (bootstrapping from the reset state would teach the critic nonsense).
  bool diverged() const { return truncated && !message.empty(); }
};

// The env could not be reached (the env server died or is restarting). The trainer waits for
// it (Env::waitUntilAvailable) and repeats the interrupted episode.
class EnvUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Env {
 public:
  virtual ~Env() = default;
  virtual const EnvSpec& spec() const = 0;

  // Starts an episode in `slot` from the initial state of `seed` (>= 0). Writes obs_dim values.
  virtual void reset(int slot, uint64_t seed, double* obs) = 0;
  // One step of one slot; the action lies in the box. Throws EnvUnavailable when the env is
  // gone, std::runtime_error when it refused the step (a bug in the trainer, not a user error).
  virtual StepOutcome step(int slot, const double* action, double* obs) = 0;
  // One step of every slot whose active flag is set (num_slots flags). actions and obs are
  // num_slots x dim, row-major; out has num_slots entries (inactive ones untouched). The default
  // steps the active slots one by one.
  virtual void stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                         std::vector<StepOutcome>& out);

  // After an EnvUnavailable: waits up to timeout seconds for the env to come back. Returns
  // false if it did not (the trainer then gives up with a clear message).
  virtual bool waitUntilAvailable(double timeout_seconds) {
    (void)timeout_seconds;
    return true;
  }
  // A human-readable name for messages ("/env (Hopper-v3)").
  virtual std::string describe() const { return spec().env_id; }
};

}  // namespace cemsac::algo
