// The env interface over the in-process MuJoCo tasks (mujoco_env_server's core library): the
// same physics as the env server without ROS transport, for benchmarks and learning tests.
#pragma once

#include <memory>
#include <string>

#include <mujoco_env_server/env_pool.hpp>

#include "cemsac/env/env.hpp"

namespace cemsac::algo {

class MujocoEnv : public Env {
 public:
  // num_slots env slots of task `env_id` (an id, or a task file: spec().env_id is then its id),
  // stepped in parallel by step_batch on `threads` threads (0: one per core, at most num_slots).
  MujocoEnv(const std::string& env_id, int num_slots = 1,
            env::ContactForces contact_forces = env::ContactForces::kBenchmark, int threads = 0);

  const EnvSpec& spec() const override { return spec_; }
  void reset(int slot, uint64_t seed, double* obs) override;
  StepOutcome step(int slot, const double* action, double* obs) override;
  void stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                 std::vector<StepOutcome>& out) override;

  env::EnvPool& pool() { return *pool_; }

 private:
  EnvSpec spec_;
  std::unique_ptr<env::EnvPool> pool_;
  env::BatchResult batch_;
};

}  // namespace cemsac::algo
