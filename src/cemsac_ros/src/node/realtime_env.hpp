// An env that runs no faster than real time: each step (or batch step) of the wrapped env takes
// at least the task's dt of wall time, so that a policy replayed while someone watches in rviz
// moves at the speed of the simulated robot. Used by cemsac_evaluate when viewing.
#pragma once

#include <chrono>
#include <thread>
#include <vector>

#include "cemsac/env/env.hpp"

namespace cemsac::node {

// An env that passes every call to another; a decorator overrides what it adds to.
class ForwardingEnv : public algo::Env {
 public:
  explicit ForwardingEnv(algo::Env& inner) : inner_(inner) {}
  const algo::EnvSpec& spec() const override { return inner_.spec(); }
  void reset(int slot, uint64_t seed, double* obs) override { inner_.reset(slot, seed, obs); }
  algo::StepOutcome step(int slot, const double* action, double* obs) override {
    return inner_.step(slot, action, obs);
  }
  void stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                 std::vector<algo::StepOutcome>& out) override {
    inner_.stepBatch(actions, active, obs, out);
  }
  bool waitUntilAvailable(double timeout_seconds) override { return inner_.waitUntilAvailable(timeout_seconds); }
  std::string describe() const override { return inner_.describe(); }

 protected:
  algo::Env& inner_;
};

class RealTimeEnv : public ForwardingEnv {
 public:
  explicit RealTimeEnv(algo::Env& inner) : ForwardingEnv(inner) {}
  void reset(int slot, uint64_t seed, double* obs) override {
    inner_.reset(slot, seed, obs);
    next_ = Clock::now();
  }
  algo::StepOutcome step(int slot, const double* action, double* obs) override {
    pace();
    return inner_.step(slot, action, obs);
  }
  void stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                 std::vector<algo::StepOutcome>& out) override {
    pace();  // one dt per batch: the slots run side by side in simulated time
    inner_.stepBatch(actions, active, obs, out);
  }

 private:
  using Clock = std::chrono::steady_clock;
  void pace() {
    std::this_thread::sleep_until(next_);
    // a late step (a slow policy, a busy machine) does not make the next ones hurry
    next_ = std::max(next_, Clock::now() - std::chrono::milliseconds(1)) +
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(inner_.spec().dt));
  }
  Clock::time_point next_ = Clock::now();
};

}  // namespace cemsac::node
