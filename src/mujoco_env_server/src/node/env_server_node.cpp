#include "env_server_node.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include <ros/network.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <cemsac_msgs/EnvState.h>
#include <cemsac_msgs/EpisodeSummary.h>
#include <cemsac_common/ros_param_source.hpp>

#include "mujoco_env_server/task_file.hpp"

namespace cemsac::env {
namespace {

std::string validIds() {
  std::string s;
  for (const auto& id : taskIds()) s += (s.empty() ? "" : ", ") + id;
  return s;
}

std::string firstNonFinite(const std::vector<double>& v, const char* name) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      return std::string(name) + "[" + std::to_string(i) + "] is " + (std::isnan(v[i]) ? "NaN" : "infinite") +
             ": every value must be finite";
    }
  }
  return "";
}

}  // namespace

void EnvServerConfig::validate() const {
  if (env_id.empty() && task_file.empty()) {
    throw std::invalid_argument("parameter ~env is required: one of " + validIds() +
                                ", or a task file (~task_file or ~env ending in .yaml)");
  }
  if (!env_id.empty() && !task_file.empty()) {
    throw std::invalid_argument("parameters ~env (" + env_id + ") and ~task_file (" + task_file +
                                ") are both set: give one (a task file names its own task id)");
  }
  if (!task_file.empty() && !isTaskFilePath(task_file)) {
    throw std::invalid_argument("parameter ~task_file must name a .yaml or .yml file, got '" + task_file + "'");
  }
  // a task file is checked when it loads (its own messages name the key and the line)
  if (task_file.empty() && !isTaskFilePath(env_id)) findTaskSpec(env_id);  // throws with the valid ids
  common::checkInRange("num_envs", num_envs, 1, kMaxSlots);
  common::checkAtLeast<int64_t>("seed", seed, 0);
  common::checkInRange("threads", threads, 0, kMaxThreads, kThreadsNote);
}

EnvServerConfig EnvServerConfig::fromParameters(const ros::NodeHandle& pnh) {
  common::ParamReader params =
      common::rosParamReader(pnh, "env_server", "`roslaunch mujoco_env_server env_server.launch --ros-args`");
  EnvServerConfig c;
  const std::optional<std::string> env =
      params.text("env", "the task id: one of " + validIds() + ", or a task file (*.yaml)");
  if (env) c.env_id = *env;
  const std::optional<std::string> task_file =
      params.text("task_file", "a task file (*.yaml: your robot's model, reward, observation; docs/task_files.md)");
  if (task_file) c.task_file = *task_file;
  if (auto n = params.integer("num_envs", "the number of env slots, 1..1024", 1, kMaxSlots)) {
    c.num_envs = static_cast<int>(*n);
  }
  if (auto n = params.integer("seed", "the root seed of the slots' reset noise, >= 0")) c.seed = *n;
  if (auto s = params.text("contact_forces", "benchmark or computed")) {
    try {
      c.contact_forces = parseContactForces(*s);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("parameter ~") + e.what());
    }
  }
  if (auto b = params.flag("publish_state", "publish ~state once per env step")) c.publish_state = *b;
  if (auto n = params.integer("threads", "stepping threads, 0..256, 0 = one per core", 0, kMaxThreads, kThreadsNote)) {
    c.threads = static_cast<int>(*n);
  }
  c.view = ViewConfig::read(params, c.num_envs);
  // after every read, so that a typo of a key (_evn:=Hopper-v3) is named as one
  params.rejectUnknown();
  if (!env && !task_file) {
    throw std::invalid_argument("parameter ~env is required (for example _env:=Hopper-v3): one of " + validIds() +
                                "; or give a task file: _task_file:=my_robot.yaml");
  }
  c.validate();
  return c;
}

EnvServerNode::EnvServerNode(const ros::NodeHandle& pnh, const EnvServerConfig& config) : pnh_(pnh), config_(config) {
  config_.validate();
  const std::string source = config_.taskSource();
  const LoadedTask task = loadTask(source);
  // a task file names its own id: the node serves and reports that one (config_ is not
  // validated again: it now holds both the id and the file)
  config_.env_id = task.task->spec().id;
  config_.task_file = isTaskFilePath(source) ? source : "";
  pool_ = std::make_unique<EnvPool>(task, config_.num_envs, EnvOptions{config_.contact_forces},
                                    static_cast<uint64_t>(config_.seed), config_.threads);
  info_.resize(pool_->slot(0).infoDim());
}

void EnvServerNode::advertise() {
  // deep queues: a step publishes at thousands per second, and a subscriber that records (a
  // bag of an evaluation) must not lose messages while the machine is busy; with no subscriber
  // nothing is queued
  state_pub_ = pnh_.advertise<cemsac_msgs::EnvState>("state", 20000);
  episode_pub_ = pnh_.advertise<cemsac_msgs::EpisodeSummary>("episode", 1000);
  get_spec_srv_ = pnh_.advertiseService("get_spec", &EnvServerNode::onGetSpec, this);
  reset_srv_ = pnh_.advertiseService("reset", &EnvServerNode::onReset, this);
  step_srv_ = pnh_.advertiseService("step", &EnvServerNode::onStep, this);
  step_batch_srv_ = pnh_.advertiseService("step_batch", &EnvServerNode::onStepBatch, this);
  get_state_srv_ = pnh_.advertiseService("get_state", &EnvServerNode::onGetState, this);
  set_state_srv_ = pnh_.advertiseService("set_state", &EnvServerNode::onSetState, this);
  view_ = SlotView::create(pnh_, config_.view, pool_->slot(0));

  const EnvSlot& e = pool_->slot(0);
  const std::string from = config_.task_file.empty() ? "" : " from task file " + config_.task_file;
  ROS_INFO(
      "env_server: serving %s%s (MuJoCo %s) with %d slot(s) on %d thread(s), seed %ld, contact_forces=%s, "
      "observation %d, action %d, dt %g",
      config_.env_id.c_str(), from.c_str(), mujocoVersionString().c_str(), pool_->size(), pool_->threads(),
      static_cast<long>(config_.seed), toString(config_.contact_forces).c_str(), e.observationDim(), e.actionDim(),
      e.dt());
}

std::string EnvServerNode::checkIndex(int env_index) const {
  if (env_index < 0 || env_index >= pool_->size()) {
    return "env_index " + std::to_string(env_index) + " does not exist: this server has " +
           std::to_string(pool_->size()) + " slot(s), valid indices are 0.." + std::to_string(pool_->size() - 1);
  }
  return "";
}

// Step.srv and StepBatch.srv give their status constants the same values (one meaning each)
#define CEMSAC_SAME_STATUS(name)                                                                                       \
  static_assert(                                                                                                       \
      static_cast<int>(cemsac_msgs::Step::Response::name) == static_cast<int>(cemsac_msgs::StepBatch::Response::name), \
      "Step.srv and StepBatch.srv must give " #name " the same value")
CEMSAC_SAME_STATUS(OK);
CEMSAC_SAME_STATUS(DIVERGED);
CEMSAC_SAME_STATUS(BAD_REQUEST);
CEMSAC_SAME_STATUS(NEVER_RESET);
CEMSAC_SAME_STATUS(EPISODE_OVER);
#undef CEMSAC_SAME_STATUS

uint8_t EnvServerNode::refusalStatus(const EnvSlot& e) {
  return e.episodeEnd() == EpisodeEnd::kNone ? cemsac_msgs::Step::Response::NEVER_RESET
                                             : cemsac_msgs::Step::Response::EPISODE_OVER;
}

bool EnvServerNode::getSpec(const cemsac_msgs::GetSpec::Request&, cemsac_msgs::GetSpec::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  const EnvSlot& e = pool_->slot(0);
  res.env_id = config_.env_id;
  res.observation_dim = e.observationDim();
  res.action_dim = e.actionDim();
  res.action_low = e.actionLow();
  res.action_high = e.actionHigh();
  res.max_episode_steps = e.spec().max_episode_steps;
  res.dt = e.dt();
  res.num_envs = pool_->size();
  res.nq = e.nq();
  res.nv = e.nv();
  res.contact_forces = toString(config_.contact_forces);
  res.frame_skip = e.spec().frame_skip;
  res.timestep = e.model()->opt.timestep;
  return true;
}

bool EnvServerNode::reset(const std::string& caller, const cemsac_msgs::Reset::Request& req,
                          cemsac_msgs::Reset::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.message = claim(caller);
  if (!res.message.empty()) return true;
  res.message = checkIndex(req.env_index);
  if (!res.message.empty()) return true;
  EnvSlot& e = pool_->slot(req.env_index);
  if (req.seed >= 0) e.reseed(static_cast<uint64_t>(req.seed));
  res.observation.resize(e.observationDim());
  e.reset(res.observation.data());
  if (view_) view_->onNewState(req.env_index, e);
  res.success = true;
  return true;
}

bool EnvServerNode::step(const std::string& caller, const cemsac_msgs::Step::Request& req,
                         cemsac_msgs::Step::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  using Res = cemsac_msgs::Step::Response;
  res.status = Res::BAD_REQUEST;
  res.message = claim(caller);
  if (!res.message.empty()) return true;
  res.message = checkIndex(req.env_index);
  if (!res.message.empty()) return true;
  EnvSlot& e = pool_->slot(req.env_index);
  res.message = e.checkCanStep();
  if (!res.message.empty()) {
    res.status = refusalStatus(e);
    return true;
  }
  res.message = e.checkAction(req.action.data(), req.action.size());
  if (!res.message.empty()) return true;

  res.observation.resize(e.observationDim());
  const StepResult r = e.step(req.action.data(), res.observation.data(), info_.data());
  res.success = true;
  res.status = r.end == EpisodeEnd::kDiverged ? Res::DIVERGED : Res::OK;
  res.reward = r.reward;
  res.terminated = r.terminated;
  res.truncated = r.truncated;
  res.episode_step = r.episode_step;
  res.info_keys = e.task().infoKeys();
  res.info_values = info_;
  if (r.end == EpisodeEnd::kDiverged) res.message = e.endReason();
  publishStep(req.env_index, req.action.data(), res.observation.data(), r.reward, r.terminated, r.truncated,
              r.episode_step);
  if (r.end != EpisodeEnd::kNone) publishEpisodeEnd(req.env_index);
  return true;
}

bool EnvServerNode::stepBatch(const std::string& caller, const cemsac_msgs::StepBatch::Request& req,
                              cemsac_msgs::StepBatch::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  using Res = cemsac_msgs::StepBatch::Response;
  const int n = pool_->size();
  res.status = Res::BAD_REQUEST;
  res.message = claim(caller);
  if (!res.message.empty()) return true;
  if (!req.active.empty() && req.active.size() != static_cast<size_t>(n)) {
    res.message = "active has " + std::to_string(req.active.size()) + " flags but this server has " +
                  std::to_string(n) + " slots: send one flag per slot, or none to step every slot";
    return true;
  }
  const uint8_t* active = req.active.empty() ? nullptr : req.active.data();
  int refused = -1;
  res.message = pool_->checkBatch(req.actions.data(), req.actions.size(), active, &refused);
  if (!res.message.empty()) {
    // a slot that cannot step at all, or one whose action is bad (BAD_REQUEST)
    if (refused >= 0 && !pool_->slot(refused).running()) res.status = refusalStatus(pool_->slot(refused));
    return true;
  }
  pool_->stepBatch(req.actions.data(), batch_, active);
  const int na = pool_->slot(0).actionDim();
  const int no = pool_->slot(0).observationDim();
  res.success = true;
  res.status = Res::OK;
  res.diverged.assign(n, 0);
  res.observations = batch_.observations;
  res.rewards = batch_.rewards;
  res.terminated.assign(batch_.terminated.begin(), batch_.terminated.end());
  res.truncated.assign(batch_.truncated.begin(), batch_.truncated.end());
  res.episode_steps.assign(batch_.episode_steps.begin(), batch_.episode_steps.end());
  for (int i = 0; i < n; ++i) {
    if (active && !active[i]) continue;
    publishStep(i, req.actions.data() + static_cast<size_t>(i) * na,
                batch_.observations.data() + static_cast<size_t>(i) * no, batch_.rewards[i], batch_.terminated[i],
                batch_.truncated[i], batch_.episode_steps[i]);
    const EnvSlot& e = pool_->slot(i);
    if (e.episodeEnd() != EpisodeEnd::kNone) {
      publishEpisodeEnd(i);
      if (e.episodeEnd() == EpisodeEnd::kDiverged) {
        res.status = Res::DIVERGED;
        res.diverged[i] = 1;
        res.message += (res.message.empty() ? "" : "; ") + ("env slot " + std::to_string(i) + ": " + e.endReason());
      }
    }
  }
  return true;
}

bool EnvServerNode::onGetState(cemsac_msgs::GetState::Request& req, cemsac_msgs::GetState::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.message = checkIndex(req.env_index);
  if (!res.message.empty()) return true;
  const PhysicsState s = pool_->slot(req.env_index).getState();
  res.success = true;
  res.qpos = s.qpos;
  res.qvel = s.qvel;
  res.time = s.time;
  return true;
}

bool EnvServerNode::onSetState(Event<cemsac_msgs::SetState>& event) {
  const cemsac_msgs::SetState::Request& req = event.getRequest();
  cemsac_msgs::SetState::Response& res = event.getResponse();
  std::lock_guard<std::mutex> lock(mutex_);
  res.message = claim(event.getCallerName());
  if (!res.message.empty()) return true;
  res.message = checkIndex(req.env_index);
  if (!res.message.empty()) return true;
  EnvSlot& e = pool_->slot(req.env_index);
  if (req.qpos.size() != static_cast<size_t>(e.nq()) || req.qvel.size() != static_cast<size_t>(e.nv())) {
    res.message = "state has qpos of " + std::to_string(req.qpos.size()) + " and qvel of " +
                  std::to_string(req.qvel.size()) + " values but " + config_.env_id +
                  " has nq=" + std::to_string(e.nq()) + ", nv=" + std::to_string(e.nv()) + " (see ~get_spec)";
    return true;
  }
  res.message = firstNonFinite(req.qpos, "qpos");
  if (res.message.empty()) res.message = firstNonFinite(req.qvel, "qvel");
  if (!res.message.empty()) return true;
  res.observation.resize(e.observationDim());
  e.setQposQvel(req.qpos.data(), req.qvel.data(), res.observation.data());
  if (view_) view_->onNewState(req.env_index, e);
  res.success = true;
  return true;
}

namespace {
// Whether the node `name` is alive: the master knows it and it answers on its API (a killed
// node stays registered until another takes its name).
bool nodeAlive(const std::string& name) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = name;
  if (!ros::master::execute("lookupNode", args, result, payload, false)) return false;
  std::string host;
  uint32_t port = 0;
  if (payload.getType() != XmlRpc::XmlRpcValue::TypeString ||
      !ros::network::splitURI(static_cast<std::string>(payload), host, port)) {
    return false;
  }
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue ping, answer;
  ping[0] = ros::this_node::getName();
  const bool ok = client.execute("getPid", ping, answer);
  client.close();
  return ok;
}
}  // namespace

std::string EnvServerNode::claim(const std::string& caller) {
  if (caller.empty() || caller == user_) return "";
  if (!user_.empty() && nodeAlive(user_)) {
    return "this env server's slots are in use by " + user_ +
           " (a second trainer would step the first one's episodes): start an env server of its own for " + caller +
           " (rosrun mujoco_env_server env_server __name:=env2 " +
           (config_.task_file.empty() ? "_env:=" + config_.env_id : "_task_file:=" + config_.task_file) +
           ") and set the client's ~env_server to it";
  }
  if (!user_.empty()) ROS_INFO("env_server: %s is gone; its slots go to %s", user_.c_str(), caller.c_str());
  user_ = caller;
  return "";
}

void EnvServerNode::publishStep(int slot, const double* action, const double* observation, double reward,
                                bool terminated, bool truncated, int episode_step) {
  const EnvSlot& e = pool_->slot(slot);
  // one stamp for the state and its view: a bag's state replays to exactly this TF
  const ros::Time stamp = ros::Time::now();
  if (view_) view_->onStep(slot, e, stamp);
  if (!config_.publish_state || state_pub_.getNumSubscribers() == 0) return;
  cemsac_msgs::EnvState msg;
  msg.header.stamp = stamp;
  msg.env_index = slot;
  msg.episode = e.episodeIndex();
  msg.episode_step = episode_step;
  msg.observation.assign(observation, observation + e.observationDim());
  msg.action.assign(action, action + e.actionDim());
  msg.qpos.assign(e.data()->qpos, e.data()->qpos + e.nq());
  msg.qvel.assign(e.data()->qvel, e.data()->qvel + e.nv());
  msg.reward = reward;
  msg.terminated = terminated;
  msg.truncated = truncated;
  state_pub_.publish(msg);
}

void EnvServerNode::publishEpisodeEnd(int slot) {
  const EnvSlot& e = pool_->slot(slot);
  cemsac_msgs::EpisodeSummary msg;
  msg.header.stamp = ros::Time::now();
  msg.env_index = slot;
  msg.episode = e.episodeIndex();
  msg.return_ = e.episodeReturn();
  msg.length = e.episodeStep();
  msg.terminated = e.episodeEnd() == EpisodeEnd::kTerminated;
  msg.truncated = !msg.terminated;
  msg.reason = e.endReason();
  episode_pub_.publish(msg);
}

}  // namespace cemsac::env
