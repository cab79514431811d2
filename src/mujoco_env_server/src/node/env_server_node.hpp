// The env server node: the ROS services and topics over an EnvPool (see cemsac_msgs/srv/*.srv
// for the contract). Service callbacks never throw on a client's mistake: they answer
// success=false with a message saying what was wrong (and for ~step and ~step_batch a status
// code saying which kind of wrong), and the slot is left unchanged.
//
// The same node runs as a process of its own (env_server) or as a nodelet
// (mujoco_env_server/EnvServer). As a nodelet it also offers the contract in-process
// (cemsac_msgs::EnvServerHandle): a trainer nodelet in the same manager calls these methods
// directly, while the services and topics stay up for every other client. A mutex serialises
// the calls, since a nodelet's service callbacks and an in-process client run on different threads.
#pragma once

#include <ros/ros.h>

#include <memory>
#include <mutex>
#include <string>

#include <cemsac_msgs/env_server_handle.h>

#include <cemsac_msgs/GetSpec.h>
#include <cemsac_msgs/GetState.h>
#include <cemsac_msgs/Reset.h>
#include <cemsac_msgs/SetState.h>
#include <cemsac_msgs/Step.h>
#include <cemsac_msgs/StepBatch.h>

#include "mujoco_env_server/env_pool.hpp"
#include "view_publisher.hpp"

namespace cemsac::env {

// The node's parameters, read from its private namespace, kept apart from the ROS loading.
struct EnvServerConfig {
  static constexpr int kMaxSlots = 1024, kMaxThreads = 256;
  static constexpr const char* kThreadsNote = "0 = one per core, at most num_envs";

  std::string env_id;     // ~env: a task id, or a task file (*.yaml); this or ~task_file is required
  std::string task_file;  // ~task_file: a task file (docs/task_files.md); "" = none
  int num_envs = 1;       // ~num_envs, 1..kMaxSlots
  int64_t seed = 0;       // ~seed, >= 0
  ContactForces contact_forces = ContactForces::kBenchmark;  // ~contact_forces
  bool publish_state = true;                                 // ~publish_state
  int threads = 0;                                           // ~threads, 0 = min(num_envs, cores)
  ViewConfig view;                                           // ~view_slot, ~view_rate

  // Throws std::invalid_argument naming the parameter and the allowed values.
  void validate() const;
  // What loadTask() loads: the task file (given as ~task_file or as ~env), else the task id.
  const std::string& taskSource() const { return task_file.empty() ? env_id : task_file; }
  // Reads the private parameters (the view's too) with the strict reader of cemsac_common;
  // throws std::invalid_argument on a missing, bad or unknown one.
  static EnvServerConfig fromParameters(const ros::NodeHandle& pnh);
};

class EnvServerNode : public cemsac_msgs::EnvServerHandle {
 public:
  // Loads the task. Throws (with a message for the user) on a bad configuration or a model that
  // does not load.
  EnvServerNode(const ros::NodeHandle& pnh, const EnvServerConfig& config);
  // Advertises the topics and services (after an in-process registration, so that a client that
  // sees the services can also find the handle).
  void advertise();

  const EnvPool& pool() const { return *pool_; }

  // The contract (the in-process handle; the service callbacks call it with their callerid).
  // The slots are lent to one client at a time: reset, step, step_batch and set_state from
  // another client are refused (BAD_REQUEST, naming the client that holds them) while that
  // client's node is alive; get_spec and get_state are open to everyone.
  bool getSpec(const cemsac_msgs::GetSpec::Request& req, cemsac_msgs::GetSpec::Response& res) override;
  bool reset(const std::string& caller, const cemsac_msgs::Reset::Request& req,
             cemsac_msgs::Reset::Response& res) override;
  bool step(const std::string& caller, const cemsac_msgs::Step::Request& req,
            cemsac_msgs::Step::Response& res) override;
  bool stepBatch(const std::string& caller, const cemsac_msgs::StepBatch::Request& req,
                 cemsac_msgs::StepBatch::Response& res) override;

 private:
  template <class S>
  using Event = ros::ServiceEvent<typename S::Request, typename S::Response>;
  bool onGetSpec(Event<cemsac_msgs::GetSpec>& e) { return getSpec(e.getRequest(), e.getResponse()); }
  bool onReset(Event<cemsac_msgs::Reset>& e) { return reset(e.getCallerName(), e.getRequest(), e.getResponse()); }
  bool onStep(Event<cemsac_msgs::Step>& e) { return step(e.getCallerName(), e.getRequest(), e.getResponse()); }
  bool onStepBatch(Event<cemsac_msgs::StepBatch>& e) {
    return stepBatch(e.getCallerName(), e.getRequest(), e.getResponse());
  }
  bool onGetState(cemsac_msgs::GetState::Request& req, cemsac_msgs::GetState::Response& res);
  bool onSetState(Event<cemsac_msgs::SetState>& e);
  // "" when caller may use the slots (it becomes the client that holds them), else the refusal.
  // Called with mutex_ held.
  std::string claim(const std::string& caller);

  // "" when env_index names a slot, else the message to answer with.
  std::string checkIndex(int env_index) const;
  // The status of a step refused because the slot cannot step (checkCanStep() is not ""):
  // NEVER_RESET or EPISODE_OVER.
  static uint8_t refusalStatus(const EnvSlot& e);
  void publishStep(int slot, const double* action, const double* observation, double reward, bool terminated,
                   bool truncated, int episode_step);
  void publishEpisodeEnd(int slot);

  ros::NodeHandle pnh_;
  EnvServerConfig config_;
  std::mutex mutex_;  // one call at a time: service callbacks and in-process calls
  std::string user_;  // the client whose episodes the slots hold ("" = none yet)
  std::unique_ptr<EnvPool> pool_;
  BatchResult batch_;
  std::vector<double> info_;

  ros::Publisher state_pub_, episode_pub_;
  std::unique_ptr<SlotView> view_;  // rviz view of ~view_slot; null when off
  ros::ServiceServer get_spec_srv_, reset_srv_, step_srv_, step_batch_srv_, get_state_srv_, set_state_srv_;
};

}  // namespace cemsac::env
