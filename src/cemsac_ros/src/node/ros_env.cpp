#include "ros_env.hpp"

#include <cstdio>
#include <stdexcept>

#include <cemsac_common/in_process.hpp>

#include "cemsac/algo/trainer.hpp"

namespace cemsac::node {
namespace {

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

std::string startHint(const std::string& server, const std::string& env_hint) {
  return "rosrun mujoco_env_server env_server __name:=" + server.substr(1) +
         " _env:=" + (env_hint.empty() ? std::string("TASK") : env_hint);
}

// A handle reuses its response objects (the services give fresh ones): every field the server
// may leave alone starts empty, vectors keep their capacity.
void clearResponse(cemsac_msgs::GetSpec::Response& r) { r = cemsac_msgs::GetSpec::Response(); }
void clearResponse(cemsac_msgs::Reset::Response& r) {
  r.success = false;
  r.message.clear();
  r.observation.clear();
}
void clearResponse(cemsac_msgs::Step::Response& r) {
  r.success = false;
  r.status = 0;
  r.message.clear();
  r.observation.clear();
  r.reward = 0;
  r.terminated = r.truncated = false;
  r.episode_step = 0;
  r.info_keys.clear();
  r.info_values.clear();
}
void clearResponse(cemsac_msgs::StepBatch::Response& r) {
  r.success = false;
  r.status = 0;
  r.message.clear();
  r.observations.clear();
  r.rewards.clear();
  r.terminated.clear();
  r.truncated.clear();
  r.episode_steps.clear();
  r.diverged.clear();
}

std::shared_ptr<cemsac_msgs::EnvServerHandle> findHandle(const std::string& server) {
  return common::in_process::findServerAs<cemsac_msgs::EnvServerHandle>(server);
}

}  // namespace

// --- the contract ---------------------------------------------------------------------------------

algo::EnvSpec specOf(const cemsac_msgs::GetSpec::Response& r) {
  algo::EnvSpec s;
  s.env_id = r.env_id;
  s.obs_dim = static_cast<int>(r.observation_dim);
  s.act_dim = static_cast<int>(r.action_dim);
  s.action_low = r.action_low;
  s.action_high = r.action_high;
  s.max_episode_steps = static_cast<int>(r.max_episode_steps);
  s.dt = r.dt;
  s.num_slots = static_cast<int>(r.num_envs);
  s.contact_forces = r.contact_forces;
  return s;
}

algo::EnvSpec ContractEnv::fetchSpec() {
  cemsac_msgs::GetSpec g;
  if (!call(g)) throw algo::EnvUnavailable(server_ + "/get_spec failed");
  return specOf(g.response);
}

void ContractEnv::checkSameTask(const algo::EnvSpec& s) const {
  if (s.env_id != spec_.env_id || s.obs_dim != spec_.obs_dim || s.act_dim != spec_.act_dim ||
      s.num_slots != spec_.num_slots) {
    throw std::runtime_error("the env server at " + server_ + " came back serving " + s.env_id + " with " +
                             std::to_string(s.num_slots) + " slot(s), but the run uses " + spec_.env_id + " with " +
                             std::to_string(spec_.num_slots) + ": restart it with the run's env and num_envs");
  }
}

void ContractEnv::checkSize(size_t got, size_t expected, const char* what, const char* field) const {
  // a server of another implementation may answer wrongly; never read or write past a buffer
  if (got != expected) {
    throw std::runtime_error(server_ + "/" + what + " answered " + std::to_string(got) + " " + field +
                             " values where its spec (get_spec) makes " + std::to_string(expected) +
                             ": the env server breaks the contract (docs/env_contract.md)");
  }
}

template <class S>
void ContractEnv::invoke(S& srv, const char* what) {
  ++calls_;
  if (!call(srv)) throw algo::EnvUnavailable(server_ + "/" + what + " call failed (the env server is gone)");
}

template <class S>
void ContractEnv::invokeStep(S& srv, const char* what) {
  invoke(srv, what);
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

void ContractEnv::reset(int slot, uint64_t seed, double* obs) {
  cemsac_msgs::Reset r;
  r.request.env_index = slot;
  r.request.seed = static_cast<int64_t>(seed & 0x7fffffffffffffffULL);
  invoke(r, "reset");
  if (!r.response.success) throw std::runtime_error(server_ + "/reset refused the request: " + r.response.message);
  checkSize(r.response.observation.size(), spec_.obs_dim, "reset", "observation");
  std::copy(r.response.observation.begin(), r.response.observation.end(), obs);
}

algo::StepOutcome ContractEnv::step(int slot, const double* action, double* obs) {
  cemsac_msgs::Step s;
  s.request.env_index = slot;
  s.request.action.assign(action, action + spec_.act_dim);
  invokeStep(s, "step");
  checkSize(s.response.observation.size(), spec_.obs_dim, "step", "observation");
  std::copy(s.response.observation.begin(), s.response.observation.end(), obs);
  algo::StepOutcome out;
  out.reward = s.response.reward;
  out.terminated = s.response.terminated;
  out.truncated = s.response.truncated;
  if (s.response.status == cemsac_msgs::Step::Response::DIVERGED) out.message = s.response.message;
  return out;
}

void ContractEnv::stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                            std::vector<algo::StepOutcome>& out) {
  const int n = spec_.num_slots;
  auto& req = batch_srv_.request;
  req.actions.assign(actions, actions + static_cast<size_t>(n) * spec_.act_dim);
  req.active.assign(active.begin(), active.end());
  invokeStep(batch_srv_, "step_batch");
  const auto& res = batch_srv_.response;
  checkSize(res.observations.size(), static_cast<size_t>(n) * spec_.obs_dim, "step_batch", "observations");
  for (const auto& [size, field] : {std::pair<size_t, const char*>{res.rewards.size(), "rewards"},
                                    {res.terminated.size(), "terminated"},
                                    {res.truncated.size(), "truncated"},
                                    {res.diverged.size(), "diverged"}}) {
    checkSize(size, n, "step_batch", field);
  }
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

// --- services -------------------------------------------------------------------------------------

RosEnv::RosEnv(const std::string& server, double connect_timeout, const std::string& env_hint) : ContractEnv(server) {
  if (!ros::service::waitForService(server_ + "/get_spec", ros::Duration(connect_timeout))) {
    throw std::runtime_error("no env server at " + server_ + " after " + seconds(connect_timeout) +
                             " s (env_timeout): start one (" + startHint(server_, env_hint) +
                             "), set ~env_server to the server's name, or raise env_timeout");
  }
  spec_ = fetchSpec();
  connect();
}

bool RosEnv::call(cemsac_msgs::GetSpec& srv) { return ros::service::call(server_ + "/get_spec", srv); }

void RosEnv::connect() {
  reset_ = nh_.serviceClient<cemsac_msgs::Reset>(server_ + "/reset", true);
  step_ = nh_.serviceClient<cemsac_msgs::Step>(server_ + "/step", true);
  batch_ = nh_.serviceClient<cemsac_msgs::StepBatch>(server_ + "/step_batch", true);
}

bool RosEnv::waitUntilAvailable(double timeout_seconds) {
  ROS_WARN("cemsac_trainer: waiting up to %.0f s for the env server %s to come back", timeout_seconds, server_.c_str());
  // poll rather than block, so that a SIGINT during the wait still stops the run at once
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_seconds);
  algo::EnvSpec s;
  for (;;) {
    if (stopRequested()) throw algo::Interrupted("stopped while waiting for the env server");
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
  checkSameTask(s);
  connect();
  ROS_INFO("cemsac_trainer: env server %s is back; repeating the interrupted episode", server_.c_str());
  return true;
}

// --- in-process -----------------------------------------------------------------------------------

InProcessEnv::InProcessEnv(const std::string& server, const std::string& client)
    : ContractEnv(server), handle_(findHandle(server)), client_(client) {
  if (handle_.expired()) {
    throw std::runtime_error("no env server nodelet " + server_ +
                             " in this process: load mujoco_env_server/EnvServer " +
                             "into the trainer's nodelet manager, or use ~transport service");
  }
  spec_ = fetchSpec();
}

namespace {
// The handle held for the call: a server nodelet unloaded meanwhile waits for this call to answer
// and then answers false (mujoco_env_server's handle_gate.hpp).
// Its response objects are reused, so what the server may leave alone starts empty.
template <class S, class F>
bool callHandle(const std::weak_ptr<cemsac_msgs::EnvServerHandle>& weak, S& srv, F&& f) {
  const std::shared_ptr<cemsac_msgs::EnvServerHandle> h = weak.lock();
  if (!h) return false;
  clearResponse(srv.response);
  return f(*h);
}
}  // namespace

bool InProcessEnv::call(cemsac_msgs::GetSpec& srv) {
  return callHandle(handle_, srv,
                    [&](cemsac_msgs::EnvServerHandle& h) { return h.getSpec(srv.request, srv.response); });
}
bool InProcessEnv::call(cemsac_msgs::Reset& srv) {
  return callHandle(handle_, srv,
                    [&](cemsac_msgs::EnvServerHandle& h) { return h.reset(client_, srv.request, srv.response); });
}
bool InProcessEnv::call(cemsac_msgs::Step& srv) {
  return callHandle(handle_, srv,
                    [&](cemsac_msgs::EnvServerHandle& h) { return h.step(client_, srv.request, srv.response); });
}
bool InProcessEnv::call(cemsac_msgs::StepBatch& srv) {
  return callHandle(handle_, srv,
                    [&](cemsac_msgs::EnvServerHandle& h) { return h.stepBatch(client_, srv.request, srv.response); });
}

bool InProcessEnv::waitUntilAvailable(double timeout_seconds) {
  ROS_WARN("cemsac_trainer: waiting up to %.0f s for the env server nodelet %s to be loaded again", timeout_seconds,
           server_.c_str());
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_seconds);
  for (;;) {
    if (stopRequested()) throw algo::Interrupted("stopped while waiting for the env server");
    handle_ = findHandle(server_);
    if (!handle_.expired()) {
      try {
        checkSameTask(fetchSpec());
        break;
      } catch (const algo::EnvUnavailable&) {
      }
    }
    if (ros::WallTime::now() > end) return false;
    ros::WallDuration(0.2).sleep();
  }
  ROS_INFO("cemsac_trainer: env server %s is back; repeating the interrupted episode", server_.c_str());
  return true;
}

// --- choosing the transport -------------------------------------------------------------------------

Transport parseTransport(const std::string& s) {
  if (s == "auto") return Transport::kAuto;
  if (s == "service") return Transport::kService;
  if (s == "in_process") return Transport::kInProcess;
  throw std::invalid_argument("transport is \"" + s +
                              "\": use auto (in-process when the env server is a nodelet in this process, else "
                              "its services), service or in_process");
}

const char* toString(Transport t) {
  switch (t) {
    case Transport::kAuto:
      return "auto";
    case Transport::kService:
      return "service";
    case Transport::kInProcess:
      return "in_process";
  }
  return "?";
}

std::unique_ptr<ContractEnv> connectEnv(const std::string& server, double timeout, const std::string& env_hint,
                                        Transport transport, const std::atomic<bool>* stop, const std::string& client) {
  std::unique_ptr<ContractEnv> env;
  // polled, not blocked on, so that a SIGINT during the wait stops the node at once; a nodelet
  // loaded into the same manager may come up after this one, and registers before its services
  // appear, so in-process is looked at first
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  for (;;) {
    if (stop && stop->load()) throw algo::Interrupted("stopped while waiting for the env server " + server);
    if (transport != Transport::kService && findHandle(server)) {
      env = std::make_unique<InProcessEnv>(server, client.empty() ? ros::this_node::getName() : client);
      break;
    }
    if (transport != Transport::kInProcess && ros::service::exists(server + "/get_spec", false)) {
      env = std::make_unique<RosEnv>(server, timeout, env_hint);
      break;
    }
    if (ros::WallTime::now() > end) {
      throw std::runtime_error(
          transport == Transport::kInProcess
              ? "no env server nodelet " + server + " in this process after " + seconds(timeout) +
                    " s (env_timeout): load mujoco_env_server/EnvServer into the trainer's nodelet manager "
                    "(train.launch transport:=nodelet), or use ~transport service"
              : "no env server at " + server + " after " + seconds(timeout) + " s (env_timeout): start one (" +
                    startHint(server, env_hint) + "), set ~env_server to the server's name, or raise env_timeout");
    }
    ros::WallDuration(0.05).sleep();
  }
  env->setStopFlag(stop);
  return env;
}

}  // namespace cemsac::node
