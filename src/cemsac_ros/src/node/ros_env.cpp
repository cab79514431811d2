#include "ros_env.hpp"

#include <cstdio>
#include <stdexcept>

#include "cemsac/algo/trainer.hpp"

#include <cemsac_msgs/GetSpec.h>
#include <cemsac_msgs/Reset.h>
#include <cemsac_msgs/Step.h>

namespace cemsac::node {

RosEnv::RosEnv(const std::string& server, double connect_timeout, const std::string& env_hint) : server_(server) {
  if (!ros::service::waitForService(server_ + "/get_spec", ros::Duration(connect_timeout))) {
    char secs[32];
    std::snprintf(secs, sizeof(secs), "%g", connect_timeout);
    throw std::runtime_error("no env server at " + server_ + " after " + secs +
                             " s (env_timeout): start one (rosrun mujoco_env_server env_server __name:=" +
                             server_.substr(1) + " _env:=" + (env_hint.empty() ? std::string("TASK") : env_hint) +
                             "), set ~env_server to the server's name, or raise env_timeout");
  }
  spec_ = fetchSpec();
  connect();
}

algo::EnvSpec RosEnv::fetchSpec() {
  cemsac_msgs::GetSpec g;
  if (!ros::service::call(server_ + "/get_spec", g)) throw algo::EnvUnavailable(server_ + "/get_spec failed");
  algo::EnvSpec s;
  s.env_id = g.response.env_id;
  s.obs_dim = static_cast<int>(g.response.observation_dim);
  s.act_dim = static_cast<int>(g.response.action_dim);
  s.action_low = g.response.action_low;
  s.action_high = g.response.action_high;
  s.max_episode_steps = static_cast<int>(g.response.max_episode_steps);
  s.dt = g.response.dt;
  s.num_slots = static_cast<int>(g.response.num_envs);
  s.contact_forces = g.response.contact_forces;
  return s;
}

void RosEnv::connect() {
  reset_ = nh_.serviceClient<cemsac_msgs::Reset>(server_ + "/reset", true);
  step_ = nh_.serviceClient<cemsac_msgs::Step>(server_ + "/step", true);
  batch_ = nh_.serviceClient<cemsac_msgs::StepBatch>(server_ + "/step_batch", true);
}

template <class S>
void RosEnv::call(ros::ServiceClient& client, S& srv, const char* what) {
  ++calls_;
  if (!client.isValid() || !client.call(srv)) {
    throw algo::EnvUnavailable(server_ + "/" + what + " call failed (the env server is gone)");
  }
}

template <class S>
void RosEnv::callStep(ros::ServiceClient& client, S& srv, const char* what) {
  call(client, srv, what);
  using Res = typename S::Response;
  switch (srv.response.status) {
    case Res::OK:
    case Res::DIVERGED:
      return;
    case Res::NEVER_RESET:
      // a restarted server has fresh slots: a step on one of them means the server came back
      // between two calls of an episode
      throw algo::EnvUnavailable(server_ + " restarted during an episode (" + srv.response.message + ")");
    default:  // BAD_REQUEST, EPISODE_OVER, or a code this client does not know
      throw std::runtime_error(server_ + "/" + what + " refused the request (status " +
                               std::to_string(srv.response.status) + "): " + srv.response.message);
  }
}

void RosEnv::reset(int slot, uint64_t seed, double* obs) {
  cemsac_msgs::Reset r;
  r.request.env_index = slot;
  r.request.seed = static_cast<int64_t>(seed & 0x7fffffffffffffffULL);
  call(reset_, r, "reset");
  if (!r.response.success) throw std::runtime_error(server_ + "/reset refused the request: " + r.response.message);
  std::copy(r.response.observation.begin(), r.response.observation.end(), obs);
}

algo::StepOutcome RosEnv::step(int slot, const double* action, double* obs) {
  cemsac_msgs::Step s;
  s.request.env_index = slot;
  s.request.action.assign(action, action + spec_.act_dim);
  callStep(step_, s, "step");
  std::copy(s.response.observation.begin(), s.response.observation.end(), obs);
  algo::StepOutcome out;
  out.reward = s.response.reward;
  out.terminated = s.response.terminated;
  out.truncated = s.response.truncated;
  if (s.response.status == cemsac_msgs::Step::Response::DIVERGED) out.message = s.response.message;
  return out;
}

void RosEnv::stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                       std::vector<algo::StepOutcome>& out) {
  const int n = spec_.num_slots;
  auto& req = batch_srv_.request;
  req.actions.assign(actions, actions + static_cast<size_t>(n) * spec_.act_dim);
  req.active.assign(active.begin(), active.end());
  callStep(batch_, batch_srv_, "step_batch");
  const auto& res = batch_srv_.response;
  out.resize(n);
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    std::copy_n(res.observations.begin() + static_cast<size_t>(i) * spec_.obs_dim, spec_.obs_dim,
                obs + static_cast<size_t>(i) * spec_.obs_dim);
    out[i].reward = res.rewards[i];
    out[i].terminated = res.terminated[i];
    out[i].truncated = res.truncated[i];
    // a diverged slot's episode is truncated; the reason is on the env server's ~episode topic
    out[i].message = res.diverged[i] ? "diverged (see the env server's ~episode topic)" : "";
  }
}

bool RosEnv::waitUntilAvailable(double timeout_seconds) {
  ROS_WARN("cemsac_trainer: waiting up to %.0f s for the env server %s to come back", timeout_seconds, server_.c_str());
  // poll rather than block, so that a SIGINT during the wait still stops the run at once
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_seconds);
  algo::EnvSpec s;
  for (;;) {
    if (stop_ && stop_->load()) throw algo::Interrupted("stopped while waiting for the env server");
    // the master may still list the services of a server that just died: only an answer
    // from get_spec counts, and a failed one means waiting on, not giving up
    if (ros::service::exists(server_ + "/step", false)) {
      try {
        s = fetchSpec();
        break;
      } catch (const algo::EnvUnavailable&) {
      }
    }
    if (ros::WallTime::now() > end) return false;
    ros::WallDuration(0.2).sleep();
  }
  if (s.env_id != spec_.env_id || s.obs_dim != spec_.obs_dim || s.act_dim != spec_.act_dim ||
      s.num_slots != spec_.num_slots) {
    throw std::runtime_error("the env server at " + server_ + " came back serving " + s.env_id + " with " +
                             std::to_string(s.num_slots) + " slot(s), but the run uses " + spec_.env_id + " with " +
                             std::to_string(spec_.num_slots) + ": restart it with the run's env and num_envs");
  }
  connect();
  ROS_INFO("cemsac_trainer: env server %s is back; repeating the interrupted episode", server_.c_str());
  return true;
}

}  // namespace cemsac::node
