#include "policy_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <cemsac_msgs/Action.h>
#include <cemsac_msgs/GetSpec.h>
#include <cemsac_common/ros_param_source.hpp>

#include "checkpoint_file.hpp"
#include "ros_env.hpp"

namespace cemsac::node {
namespace {

// The trainer that holds the policy needs an env for its spec only: it never steps one.
class SpecOnlyEnv : public algo::Env {
 public:
  explicit SpecOnlyEnv(algo::EnvSpec spec) : spec_(std::move(spec)) {}
  const algo::EnvSpec& spec() const override { return spec_; }
  void reset(int, uint64_t, double*) override { throw std::logic_error("policy_node has no env to reset"); }
  algo::StepOutcome step(int, const double*, double*) override {
    throw std::logic_error("policy_node has no env to step");
  }

 private:
  algo::EnvSpec spec_;
};

std::string sizes(const algo::EnvSpec& s) {
  return std::to_string(s.obs_dim) + " observations, " + std::to_string(s.act_dim) + " actions";
}

// The spec of the env server at ns (~get_spec), waiting up to timeout seconds for it.
algo::EnvSpec specOfServer(const std::string& ns, double timeout) {
  const std::string name = ns + "/get_spec";
  if (!ros::service::waitForService(name, ros::Duration(timeout))) {
    throw std::runtime_error("no env server answers " + name + " within " + std::to_string(timeout) +
                             " s: start it, or set ~env_server to the namespace of one that runs");
  }
  cemsac_msgs::GetSpec srv;
  if (!ros::service::call(name, srv)) throw std::runtime_error("the call of " + name + " failed");
  const algo::EnvSpec s = specOf(srv.response);
  if (s.action_low.size() != static_cast<size_t>(s.act_dim) || s.action_high.size() != static_cast<size_t>(s.act_dim))
    throw std::runtime_error(name + " answered an action box of another size than its action_dim");
  return s;
}

}  // namespace

CheckpointPolicy::CheckpointPolicy(const std::string& path, const std::string& which, const algo::EnvSpec* fallback) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw std::invalid_argument("checkpoint " + path + " cannot be read: name an existing .ckpt file");
  }
  CheckpointReader reader;
  openCheckpoint(path, reader);  // verified whole (length, checksum) before anything is loaded
  config_ = algo::Trainer::peekConfig(reader.stream);
  config_.policy_only = true;  // no replay buffer: gigabytes for Humanoid, and acting needs none
  run_id_ = reader.header.run_id;
  if (reader.header.has_spec) {
    spec_ = reader.header.spec;
    spec_from_checkpoint_ = true;
    if (fallback && (fallback->env_id != spec_.env_id || fallback->obs_dim != spec_.obs_dim ||
                     fallback->act_dim != spec_.act_dim)) {
      throw std::invalid_argument("the checkpoint " + path + " is a policy for " + spec_.env_id + " (" + sizes(spec_) +
                                  ") but the env server serves " + fallback->env_id + " (" + sizes(*fallback) +
                                  "): name the env server of its task, or none");
    }
  } else if (fallback) {
    spec_ = *fallback;
  } else {
    throw std::invalid_argument("the checkpoint " + path + " (format version " +
                                std::to_string(reader.header.format_version) +
                                ") does not hold its task's action box: set ~env_server to the namespace of an env "
                                "server of its task (for example _env_server:=/env), or resume the run once to "
                                "write a checkpoint of the current format");
  }
  spec_.num_slots = 1;
  which_ = which.empty() ? (config_.algo == algo::Algo::kSac ? "actor" : "mean") : which;
  if (which_.find("_stochastic") != std::string::npos) {
    throw std::invalid_argument("policy " + which_ +
                                " samples its actions: policy_node serves deterministic policies (the same "
                                "observation, the same action); choose " +
                                (config_.algo == algo::Algo::kSac ? "actor" : "mean, elite or actor"));
  }
  SpecOnlyEnv env(spec_);
  // the trainer (its networks without a buffer) lives only while it loads: the policy below owns
  // a copy of the parameters and its workspace
  auto trainer = algo::makeTrainer(config_, env);
  trainer->load(reader.stream);  // refuses another task or sizes, naming them
  reader.finish();
  policy_ = trainer->evaluationPolicy(which_);  // names the choices on a bad one
  generation_ = trainer->generation();
  total_steps_ = trainer->totalSteps();
}

CheckpointPolicy::~CheckpointPolicy() = default;

std::string CheckpointPolicy::check(const double* obs, size_t n) const {
  if (n != static_cast<size_t>(spec_.obs_dim)) {
    return "an observation of " + std::to_string(n) + " values, the policy (" + spec_.env_id + ") takes " +
           std::to_string(spec_.obs_dim);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(obs[i])) {
      char line[128];
      std::snprintf(line, sizeof(line), "observation[%zu] is %g: every value must be finite", i, obs[i]);
      return line;
    }
  }
  return "";
}

void CheckpointPolicy::act(const double* obs, double* action) { policy_(0, obs, action, unused_rng_); }

void LatencyWindow::add(double seconds) {
  // bounded between reports: a million actions in one period keep their first million latencies
  if (samples_.size() < (1u << 20)) samples_.push_back(seconds);
  ++total_;
}

std::string LatencyWindow::reportAndClear() {
  if (samples_.empty()) return "0 actions";
  const size_t total = total_;
  total_ = 0;
  std::sort(samples_.begin(), samples_.end());
  const auto at = [&](double q) {
    return samples_[std::min(samples_.size() - 1, static_cast<size_t>(q * samples_.size()))];
  };
  char line[160];
  std::snprintf(line, sizeof(line), "%zu actions, compute median %.1f us, p99 %.1f us, max %.1f us", total,
                1e6 * at(0.5), 1e6 * at(0.99), 1e6 * samples_.back());
  samples_.clear();
  return line;
}

PolicyNode::PolicyNode(ros::NodeHandle& pnh) : pnh_(pnh) {
  common::ParamReader params =
      common::rosParamReader(pnh, "policy_node", "the header of src/node/policy_node.hpp, or docs/deploy.md");
  const std::string checkpoint = params.text("checkpoint", "the .ckpt file beside a run's bag").value_or("");
  const std::string which = params.text("policy", "mean, elite or actor; \"\": actor for SAC, else mean").value_or("");
  const std::string server =
      params.text("env_server", "an env server's namespace for the task's spec; \"\": the checkpoint's").value_or("");
  const double connect_timeout =
      params.real("connect_timeout", "seconds to wait for ~env_server, 0..86400").value_or(10.0);
  common::checkInRange("connect_timeout", connect_timeout, 0.0, 86400.0, "seconds");
  const double report_every =
      params.real("report_every", "seconds between latency reports, 0 = never, 0..86400").value_or(60.0);
  common::checkInRange("report_every", report_every, 0.0, 86400.0, "seconds");
  const int queue_size =
      static_cast<int>(params.integer("queue_size", "~observation's queue, 1..10000", 1, 10000).value_or(1));
  params.rejectUnknown();
  if (checkpoint.empty()) {
    throw std::invalid_argument(
        "parameter ~checkpoint is required: the .ckpt file beside a run's bag (for example "
        "_checkpoint:=$HOME/.ros/cemsac/RUN.ckpt)");
  }
  std::unique_ptr<algo::EnvSpec> fallback;
  if (!server.empty()) fallback = std::make_unique<algo::EnvSpec>(specOfServer(server, connect_timeout));
  policy_ = std::make_unique<CheckpointPolicy>(checkpoint, which, fallback.get());
  const CheckpointPolicy& p = *policy_;
  ROS_INFO("policy_node: the %s policy of %s (%s on %s, generation %ld, %ld steps; %s, action box from %s)",
           p.which().c_str(), p.runId().c_str(), toString(p.config().algo), p.spec().env_id.c_str(),
           static_cast<long>(p.generation()), static_cast<long>(p.totalSteps()), sizes(p.spec()).c_str(),
           p.specFromCheckpoint() ? "the checkpoint" : server.c_str());

  act_srv_ = pnh_.advertiseService("act", &PolicyNode::onAct, this);
  // as deep as the input queue: a burst of observations (a replay) gets every action out
  action_pub_ = pnh_.advertise<cemsac_msgs::Action>("action", static_cast<uint32_t>(std::max(100, queue_size)));
  // no Nagle delay: one small message per control step
  obs_sub_ = pnh_.subscribe("observation", static_cast<uint32_t>(queue_size), &PolicyNode::onObservation, this,
                            ros::TransportHints().tcpNoDelay());
  report_ = report_every > 0;
  if (report_) report_timer_ = pnh_.createWallTimer(ros::WallDuration(report_every), &PolicyNode::onReport, this);
}

double PolicyNode::compute(const std::vector<double>& obs, std::vector<double>& out) {
  out.resize(static_cast<size_t>(policy_->spec().act_dim));
  std::lock_guard<std::mutex> lock(mu_);
  const auto t0 = std::chrono::steady_clock::now();
  policy_->act(obs.data(), out.data());
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report_) window_.add(dt);
  return dt;
}

bool PolicyNode::onAct(cemsac_msgs::Act::Request& req, cemsac_msgs::Act::Response& res) {
  res.message = policy_->check(req.observation.data(), req.observation.size());
  res.success = res.message.empty();
  if (!res.success) {
    std::lock_guard<std::mutex> lock(mu_);
    ++refused_;
    return true;  // the call succeeds; the answer says why there is no action
  }
  res.compute_seconds = compute(req.observation, res.action);
  return true;
}

void PolicyNode::onObservation(const cemsac_msgs::Observation::ConstPtr& msg) {
  const std::string why = policy_->check(msg->observation.data(), msg->observation.size());
  if (!why.empty()) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++refused_;
    }
    ROS_WARN_THROTTLE(1.0, "policy_node: no action for the observation on %s (stamp %u.%09u): %s",
                      obs_sub_.getTopic().c_str(), msg->header.stamp.sec, msg->header.stamp.nsec, why.c_str());
    return;
  }
  cemsac_msgs::Action a;
  a.header = msg->header;
  a.compute_seconds = compute(msg->observation, a.action);
  action_pub_.publish(a);
}

void PolicyNode::onReport(const ros::WallTimerEvent&) {
  std::string line;
  size_t refused = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (window_.count() == 0 && refused_ == 0) return;
    line = window_.reportAndClear();
    refused = refused_;
    refused_ = 0;
  }
  ROS_INFO("policy_node: %s; %zu observations refused", line.c_str(), refused);
}

}  // namespace cemsac::node
