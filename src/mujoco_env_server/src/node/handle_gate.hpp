// The in-process handle that the env server nodelet publishes in place of the node itself.
//
// Why: a client locks its handle only for one call, but a call in flight while the nodelet is
// unloaded would leave the client as the node's last owner. The node would then be destroyed in
// the client's thread after the nodelet and its callback queues are gone, and tearing down its
// services and publishers touches those queues: the nodelet manager crashed so (SIGSEGV in the
// transport rostest's unload case). With the gate the nodelet closes the handle first, which
// waits for the calls in flight, and then destroys the node itself while its queues still exist.
// A call after close() answers false, as a service call to a server that is gone does, and the
// client waits for the server to come back.
//
// The gate holds no ROS resources, so a client may hold it past the nodelet's end.
#pragma once

#include <atomic>
#include <mutex>
#include <shared_mutex>
#include <string>

#include <cemsac_msgs/env_server_handle.h>

namespace cemsac::env {

class HandleGate final : public cemsac_msgs::EnvServerHandle {
 public:
  // `server` must outlive close()
  explicit HandleGate(cemsac_msgs::EnvServerHandle* server) : server_(server) {}

  // Refuses new calls at once and returns when the calls in flight have answered; after it, the
  // server is not touched again. Idempotent.
  void close() {
    closing_.store(true);
    std::unique_lock<std::shared_mutex> lock(mutex_);
    server_ = nullptr;
  }

  bool getSpec(const cemsac_msgs::GetSpec::Request& req, cemsac_msgs::GetSpec::Response& res) override {
    return forward([&](cemsac_msgs::EnvServerHandle& s) { return s.getSpec(req, res); });
  }
  bool reset(const std::string& caller, const cemsac_msgs::Reset::Request& req,
             cemsac_msgs::Reset::Response& res) override {
    return forward([&](cemsac_msgs::EnvServerHandle& s) { return s.reset(caller, req, res); });
  }
  bool step(const std::string& caller, const cemsac_msgs::Step::Request& req,
            cemsac_msgs::Step::Response& res) override {
    return forward([&](cemsac_msgs::EnvServerHandle& s) { return s.step(caller, req, res); });
  }
  bool stepBatch(const std::string& caller, const cemsac_msgs::StepBatch::Request& req,
                 cemsac_msgs::StepBatch::Response& res) override {
    return forward([&](cemsac_msgs::EnvServerHandle& s) { return s.stepBatch(caller, req, res); });
  }

 private:
  template <class F>
  bool forward(F&& f) {
    // checked before the lock as well: calls that keep coming cannot hold close() off, whatever
    // the reader/writer preference of the platform's shared mutex
    if (closing_.load()) return false;
    std::shared_lock<std::shared_mutex> lock(mutex_);
    if (server_ == nullptr) return false;
    return f(*server_);
  }

  std::atomic<bool> closing_{false};
  std::shared_mutex mutex_;
  cemsac_msgs::EnvServerHandle* server_;
};

}  // namespace cemsac::env
