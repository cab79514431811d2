// The Env interface over a running env server's services (mujoco_env_server), with persistent
// connections. A failed call (the server died or is restarting) raises EnvUnavailable; the
// trainer then calls waitUntilAvailable(), which waits for the services to come back, reconnects
// and checks that the server still serves the same task, and repeats the interrupted episode.
#pragma once

#include <ros/ros.h>

#include <atomic>
#include <string>

#include <cemsac_msgs/StepBatch.h>

#include "cemsac/env/env.hpp"

namespace cemsac::node {

class RosEnv : public algo::Env {
 public:
  // server: the env server's namespace, e.g. "/env". Waits up to connect_timeout seconds for
  // it; throws std::runtime_error if it is not there.
  RosEnv(const std::string& server, double connect_timeout, const std::string& env_hint = "");

  const algo::EnvSpec& spec() const override { return spec_; }
  void reset(int slot, uint64_t seed, double* obs) override;
  algo::StepOutcome step(int slot, const double* action, double* obs) override;
  void stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                 std::vector<algo::StepOutcome>& out) override;
  bool waitUntilAvailable(double timeout_seconds) override;
  std::string describe() const override { return server_ + " (" + spec_.env_id + ")"; }

  // A SIGINT flag polled while waiting for a vanished server (throws algo::Interrupted).
  void setStopFlag(const std::atomic<bool>* stop) { stop_ = stop; }
  // Service calls made (for the training benchmark's transport share).
  long calls() const { return calls_; }

 private:
  algo::EnvSpec fetchSpec();
  void connect();
  // Throws EnvUnavailable when the call itself fails (the server is gone).
  template <class S>
  void call(ros::ServiceClient& client, S& srv, const char* what);
  // call() for ~step and ~step_batch, deciding on the answer's status: returns on OK and
  // DIVERGED, throws EnvUnavailable on NEVER_RESET (a server that restarted mid-episode),
  // std::runtime_error on the other refusals (a bug in the trainer).
  template <class S>
  void callStep(ros::ServiceClient& client, S& srv, const char* what);

  std::string server_;
  ros::NodeHandle nh_;
  ros::ServiceClient reset_, step_, batch_;
  algo::EnvSpec spec_;
  cemsac_msgs::StepBatch batch_srv_;
  long calls_ = 0;
  const std::atomic<bool>* stop_ = nullptr;
};

}  // namespace cemsac::node
