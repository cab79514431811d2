// policy_node: a trained policy served as a ROS node, with no trainer and no env present. It
// loads the policy from a run's checkpoint (without its replay buffer) and answers two ways:
//
//   ~act          (cemsac_msgs/Act)          observation in, deterministic action out
//   ~observation  (cemsac_msgs/Observation)  in: one action on ~action per observation
//   ~action       (cemsac_msgs/Action)       out: the observation's header, the action, the
//                                            forward pass's time
//
// An observation of the wrong length or with a non-finite value is refused with a message (on
// ~act's response; on the node's log for the topic, throttled) and no action; the node keeps
// serving. Every ~report_every seconds it logs how many actions it computed and their compute
// latency (median, 99th percentile, max).
//
// Parameters (private; read strictly: a wrong type, a value out of range or an unknown key stops
// the node at start):
//   checkpoint     the .ckpt beside a run's bag (required)
//   policy         mean | elite | actor; "" (default): actor for SAC, mean otherwise
//   env_server     "" (default) or the namespace of an env server whose ~get_spec gives the task:
//                  needed only for a checkpoint of an older format, which holds no action box;
//                  with a newer one it must serve the checkpoint's task (checked)
//   connect_timeout seconds to wait for that env server (10)
//   report_every   seconds between latency reports on the log, 0 = never (60)
//   queue_size     ~observation's subscriber queue (1: a controller wants the newest, 1..10000)
#pragma once

#include <ros/ros.h>

#include <cemsac_msgs/Act.h>
#include <cemsac_msgs/Observation.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cemsac/algo/trainer.hpp"

namespace cemsac::node {

// A checkpoint's policy, loaded for acting only (no replay buffer, no env): the ROS-free half
// of policy_node, also what bench_policy times in-process.
class CheckpointPolicy {
 public:
  // Loads `which` ("" = actor for SAC, mean otherwise) from the checkpoint. The task's spec is
  // the checkpoint's own, or fallback's when the checkpoint holds none (fallback null: an error
  // saying to name an env server). A fallback of another task than the checkpoint's, or one whose
  // sizes differ, is refused. Throws std::invalid_argument / std::runtime_error naming the file.
  CheckpointPolicy(const std::string& path, const std::string& which, const algo::EnvSpec* fallback);
  ~CheckpointPolicy();

  const algo::EnvSpec& spec() const { return spec_; }
  const algo::TrainerConfig& config() const { return config_; }
  const std::string& runId() const { return run_id_; }
  const std::string& which() const { return which_; }
  int64_t generation() const { return generation_; }
  int64_t totalSteps() const { return total_steps_; }
  bool specFromCheckpoint() const { return spec_from_checkpoint_; }

  // "" when obs (n values) is a valid observation, else what is wrong with it.
  std::string check(const double* obs, size_t n) const;
  // The deterministic action for a checked observation (act_dim values). Not thread-safe: the
  // policy has one workspace.
  void act(const double* obs, double* action);

 private:
  algo::EnvSpec spec_;
  algo::TrainerConfig config_;
  std::string run_id_, which_;
  int64_t generation_ = 0, total_steps_ = 0;
  bool spec_from_checkpoint_ = false;
  algo::Trainer::PolicyFn policy_;
  Rng unused_rng_{0};  // the policy's noise stream: a deterministic policy draws nothing
};

// Compute latencies of the last report period, in seconds.
class LatencyWindow {
 public:
  void add(double seconds);
  size_t count() const { return total_; }
  // "N actions, compute median X us, p99 Y us, max Z us"; clears the window.
  std::string reportAndClear();

 private:
  std::vector<double> samples_;
  size_t total_ = 0;
};

class PolicyNode {
 public:
  // Reads the parameters, loads the policy and advertises ~act, ~observation and ~action.
  // Throws std::exception for a bad parameter or checkpoint (the caller exits 1).
  explicit PolicyNode(ros::NodeHandle& pnh);
  const CheckpointPolicy& policy() const { return *policy_; }

 private:
  bool onAct(cemsac_msgs::Act::Request& req, cemsac_msgs::Act::Response& res);
  void onObservation(const cemsac_msgs::Observation::ConstPtr& msg);
  void onReport(const ros::WallTimerEvent&);
  // the action for obs into out; returns the compute time
  double compute(const std::vector<double>& obs, std::vector<double>& out);

  ros::NodeHandle pnh_;
  std::unique_ptr<CheckpointPolicy> policy_;
  ros::ServiceServer act_srv_;
  ros::Subscriber obs_sub_;
  ros::Publisher action_pub_;
  ros::WallTimer report_timer_;
  std::mutex mu_;  // the policy's one workspace: a nodelet manager runs callbacks on several threads
  LatencyWindow window_;
  size_t refused_ = 0;
  bool report_ = true;
};

}  // namespace cemsac::node
