// Task files: a robot of one's own as a task, from a YAML file and its MJCF model, without C++.
//
// A task file names the model (a path relative to the file), the frame skip, the episode limit
// and the reset noise, and composes the reward, the termination and the observation from a
// small fixed vocabulary that covers the locomotion family of the built-in tasks (forward
// velocity, a healthy reward, control and contact costs; qpos without its first k coordinates,
// qvel, cfrc_ext). docs/task_files.md is the user's reference; a task file that reproduces
// Hopper-v3 steps bit for bit like the built-in task (test/test_task_file.cpp).
//
// The parser lives in the ROS-free core, not in the node: a task file describes the task, like
// the built-in specs, and every user of the core (the env server node and nodelet, the trainer's
// in-process MujocoEnv, render_bag, bench_env, the gtests) loads it the same way without a
// master. yaml-cpp is a plain C++ library, so the core stays free of ROS.
//
// Errors are configuration errors: they throw TaskFileError at load time, naming the file, the
// line, the key and how to fix it. Nothing here runs inside an env step except the Task's
// methods, which allocate nothing.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "mujoco_env_server/task.hpp"

namespace cemsac::env {

// A bad task file: the message names the file, the line and the key, and says how to fix it.
class TaskFileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// An open interval (lo, hi): a value is inside when lo < value < hi (NaN never is). Either end
// may be infinite (.inf in YAML).
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool contains(double x) const { return lo < x && x < hi; }
};

// Where a body's position along an axis is read from.
enum class PositionSource {
  kJoint,  // qpos of the body's free joint (that axis) or of its slide joint along the axis, as
           // Hopper/Walker2d/HalfCheetah read qpos[0] and Ant/Humanoid read qpos[2] (the default)
  kFrame,  // the body frame's origin, xpos, as mj_step left it (Ant-v3's forward reward)
  kCom,    // the mass centre of the body's subtree, from xipos (Humanoid-v3 with body: world)
};

// reward.forward: weight * (position after - position before) / dt. Info key reward_forward,
// plus x_position and x_velocity (the position and its velocity along the axis).
struct ForwardReward {
  std::string body;  // the tracked body
  int axis = 0;      // 0, 1, 2 = x, y, z (world axes; the local axis for a slide joint)
  double weight = 1.0;
  PositionSource position = PositionSource::kJoint;
};

// reward.healthy: paid on every step while healthy, and on every step (the terminal one
// included) when unhealthy states terminate, as gym pays it. Info key reward_survive.
struct HealthyReward {
  std::string body;              // the body whose height and angle are checked
  double reward = 1.0;           // the bonus per step
  bool terminate = true;         // an unhealthy state ends the episode (terminated)
  std::optional<Range> z_range;  // the body's height, read as position says
  PositionSource z_position = PositionSource::kJoint;
  std::optional<Range> angle_range;  // qpos of the body's hinge joint (or of angle_joint)
  std::string angle_joint;           // "" = the body's only hinge joint
  std::optional<Range> state_range;  // every entry of (qpos, qvel)[state_skip:] inside it
  int state_skip = 0;
};

// reward.ctrl_cost: weight * sum(action^2) over the raw action. Info key reward_ctrl (negated).
struct CtrlCost {
  double weight = 0.0;
};

// reward.contact_cost: min(weight * sum(clip(cfrc_ext)^2), max) over every body's 6 values.
// Info key reward_contact (negated). cfrc_ext is zero unless contact_forces is computed.
struct ContactCost {
  double weight = 0.0;
  std::optional<Range> clip;  // [lo, hi] each value is clipped into before squaring
  double max = std::numeric_limits<double>::infinity();
};

// observation: qpos[qpos_skip:], qvel (clipped into +-qvel_clip), then cfrc_ext (6 per body,
// the world's included; clipped into cfrc_ext_clip) if cfrc_ext is set.
struct ObservationLayout {
  int qpos_skip = 0;
  std::optional<double> qvel_clip;
  bool cfrc_ext = false;
  std::optional<Range> cfrc_ext_clip;
};

// The parsed file. The only copy of each default; validate() checks what needs no model,
// bind-time checks (loadTaskFile) what needs it.
struct TaskFile {
  std::string path;              // the file as given
  std::string id;                // id: the env_id the server reports (default: the file name without .yaml)
  std::string model;             // model: the MJCF path, resolved against the file's directory
  int frame_skip = 1;            // frame_skip: mj_step calls per env step, >= 1
  int max_episode_steps = 1000;  // max_episode_steps: the time limit (truncation), >= 1
  ResetNoise reset_noise = ResetNoise::kUniform;  // reset_noise.distribution
  double reset_noise_scale = 0.0;                 // reset_noise.scale, >= 0
  std::optional<ForwardReward> forward;           // reward.forward
  std::optional<HealthyReward> healthy;           // reward.healthy
  std::optional<CtrlCost> ctrl_cost;              // reward.ctrl_cost
  std::optional<ContactCost> contact_cost;        // reward.contact_cost
  ObservationLayout observation;                  // observation

  // Line (1-based) of each key as written ("reward.healthy.z_range"), for messages; 0 unknown.
  std::map<std::string, int> lines;

  // Throws TaskFileError naming the key (and its line) and the fix.
  void validate() const;
  // "FILE, line N: KEY: " for a message about KEY.
  std::string where(const std::string& key) const;
};

// True for a path that names a task file (ends in .yaml or .yml), as ~env and ~task_file take it.
bool isTaskFilePath(const std::string& text);

// Reads and validates a task file (not its model). Throws TaskFileError: a missing file, a YAML
// syntax error, an unknown key (with the nearest valid one), a wrong type, a bad value or range.
TaskFile parseTaskFile(const std::string& path);

// Parses the file, compiles its model and binds the task: every body and joint it names must
// exist and have the kind the vocabulary needs. Throws TaskFileError (MuJoCo's own message for
// a model that does not compile).
LoadedTask loadTaskFile(const std::string& path);

}  // namespace cemsac::env
