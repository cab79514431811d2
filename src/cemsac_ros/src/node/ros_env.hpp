// The Env interface over the env server's contract (cemsac_msgs/srv: GetSpec, Reset, Step,
// StepBatch), on one of two transports:
//   RosEnv        the services, with persistent connections (a server in another process or on
//                 another machine);
//   InProcessEnv  the handle of an env server nodelet loaded into this process
//                 (cemsac_msgs::EnvServerHandle): the same requests, responses and status codes,
//                 without serialisation or a TCP round trip.
// ContractEnv holds what both share: the spec, the decisions on the status codes, the check that
// a server that came back serves the same task. A failed call (the server died, restarted or was
// unloaded) raises EnvUnavailable; the trainer then calls waitUntilAvailable() and repeats the
// interrupted episode. connectEnv() picks the transport (~transport: auto, service, in_process).
#pragma once

#include <ros/ros.h>

#include <atomic>
#include <memory>
#include <string>

#include <cemsac_msgs/GetSpec.h>
#include <cemsac_msgs/Reset.h>
#include <cemsac_msgs/Step.h>
#include <cemsac_msgs/StepBatch.h>
#include <cemsac_msgs/env_server_handle.h>

#include "cemsac/env/env.hpp"

namespace cemsac::node {

// The trainer's view of an env server's ~get_spec answer (the sizes are not checked here).
algo::EnvSpec specOf(const cemsac_msgs::GetSpec::Response& r);

class ContractEnv : public algo::Env {
 public:
  const algo::EnvSpec& spec() const override { return spec_; }
  void reset(int slot, uint64_t seed, double* obs) override;
  algo::StepOutcome step(int slot, const double* action, double* obs) override;
  void stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                 std::vector<algo::StepOutcome>& out) override;
  std::string describe() const override { return server_ + " (" + spec_.env_id + ")"; }

  // "service" or "in_process"
  virtual const char* transport() const = 0;
  // A SIGINT flag polled while waiting for a vanished server (throws algo::Interrupted).
  void setStopFlag(const std::atomic<bool>* stop) { stop_ = stop; }
  // Calls made (for the training benchmark's transport share).
  long calls() const { return calls_; }

 protected:
  explicit ContractEnv(std::string server) : server_(std::move(server)) {}
  // One call over the transport; false when the server could not be reached (a service call
  // that failed, a nodelet that was unloaded).
  virtual bool call(cemsac_msgs::GetSpec& srv) = 0;
  virtual bool call(cemsac_msgs::Reset& srv) = 0;
  virtual bool call(cemsac_msgs::Step& srv) = 0;
  virtual bool call(cemsac_msgs::StepBatch& srv) = 0;

  // get_spec, as an EnvSpec; throws EnvUnavailable when the server cannot be reached
  algo::EnvSpec fetchSpec();
  // After the server came back: throws (naming both) unless it serves the run's task and slots.
  void checkSameTask(const algo::EnvSpec& s) const;
  bool stopRequested() const { return stop_ && stop_->load(); }
  // Throws std::runtime_error naming the call and the field unless got == expected.
  void checkSize(size_t got, size_t expected, const char* what, const char* field) const;

  std::string server_;
  algo::EnvSpec spec_;

 private:
  // call(), counted; throws EnvUnavailable when the transport fails
  template <class S>
  void invoke(S& srv, const char* what);
  // invoke() for ~step and ~step_batch, deciding on the answer's status: returns on OK and
  // DIVERGED, throws EnvUnavailable on NEVER_RESET (a server that restarted mid-episode),
  // std::runtime_error on the other refusals (a bug in the trainer).
  template <class S>
  void invokeStep(S& srv, const char* what);

  cemsac_msgs::StepBatch batch_srv_;
  long calls_ = 0;
  const std::atomic<bool>* stop_ = nullptr;
};

class RosEnv : public ContractEnv {
 public:
  // server: the env server's namespace, e.g. "/env". Waits up to connect_timeout seconds for
  // it; throws std::runtime_error if it is not there.
  RosEnv(const std::string& server, double connect_timeout, const std::string& env_hint = "");
  const char* transport() const override { return "service"; }
  bool waitUntilAvailable(double timeout_seconds) override;

 protected:
  bool call(cemsac_msgs::GetSpec& srv) override;
  bool call(cemsac_msgs::Reset& srv) override { return reset_.isValid() && reset_.call(srv); }
  bool call(cemsac_msgs::Step& srv) override { return step_.isValid() && step_.call(srv); }
  bool call(cemsac_msgs::StepBatch& srv) override { return batch_.isValid() && batch_.call(srv); }

 private:
  void connect();
  ros::NodeHandle nh_;
  ros::ServiceClient reset_, step_, batch_;
};

class InProcessEnv : public ContractEnv {
 public:
  // The server nodelet registered under `server` in this process (throws if there is none);
  // client: this client's name for the server (the node's, as a service call's callerid).
  InProcessEnv(const std::string& server, const std::string& client);
  const char* transport() const override { return "in_process"; }
  bool waitUntilAvailable(double timeout_seconds) override;

 protected:
  bool call(cemsac_msgs::GetSpec& srv) override;
  bool call(cemsac_msgs::Reset& srv) override;
  bool call(cemsac_msgs::Step& srv) override;
  bool call(cemsac_msgs::StepBatch& srv) override;

 private:
  // held weakly: an unloaded server is gone (EnvUnavailable), as a dead process is
  std::weak_ptr<cemsac_msgs::EnvServerHandle> handle_;
  std::string client_;
};

// How the trainer reaches its env server (~transport):
//   auto        in-process when a server of that name is loaded in this process (the trainer
//               runs as a nodelet beside it), else its services;
//   service     always the services;
//   in_process  the nodelet in this process only (an error if it does not come within timeout).
enum class Transport { kAuto, kService, kInProcess };
Transport parseTransport(const std::string& s);  // throws std::invalid_argument naming the values
const char* toString(Transport t);

// Waits up to timeout seconds for the server on the chosen transport; throws
// std::runtime_error naming what to start when it is not there, algo::Interrupted when stop is
// set meanwhile. client: the client's name in-process ("": this process's node name; a nodelet
// gives its own, as the server lends its slots to one client at a time).
std::unique_ptr<ContractEnv> connectEnv(const std::string& server, double timeout, const std::string& env_hint,
                                        Transport transport, const std::atomic<bool>* stop,
                                        const std::string& client = "");

}  // namespace cemsac::node
