// The robot for rviz: one TF frame per MuJoCo body (each under its parent body, the top ones
// under the world frame) on /tf, and the visible geoms as a latched visualization_msgs/MarkerArray
// in their bodies' frames (frame_locked: rviz moves them with TF). The markers are sent once at
// start and then again every 2 s while TF is published: rviz hides for good a marker that
// arrived before its frame's first transform, which a latched message usually does.
//
// Used by the env server for one chosen slot (~view_slot; off by default, then nothing is
// created and training pays nothing) and by state_view, which replays recorded qpos from a bag.
// Poses come from forward kinematics of the slot's qpos on the scene's own data (scene.hpp), so
// a recorded qpos replays exactly the TF the live view published for it.
#pragma once

#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>
#include <string>

#include <cemsac_common/param_reader.hpp>

#include "mujoco_env_server/env_slot.hpp"
#include "mujoco_env_server/scene.hpp"

namespace cemsac::env {

// The env server's view parameters (private): ~view_slot (int, -1 = off, the default),
// ~view_rate (Hz of TF messages at most, wall clock; 0 = the task's real time, 1/dt).
struct ViewConfig {
  int slot = -1;
  double rate = 0.0;
  std::string world_frame = "world";

  bool enabled() const { return slot >= 0; }
  // Reads ~view_slot and ~view_rate with the env server's reader. Throws std::invalid_argument
  // naming the parameter: a value of the wrong type (a string or a non-integral number for
  // ~view_slot, a word for ~view_rate), a slot the server does not have, a negative or
  // non-finite rate.
  static ViewConfig read(common::ParamReader& params, int num_envs);
};

// The markers of a scene: one per shape (a capsule is a cylinder and two spheres), in namespace
// "geoms", ids from 0, frame_locked, stamp 0 (use the latest TF). A plane becomes a thin box
// whose top face is the plane (an infinite MuJoCo plane, size 0, is drawn 100 m wide).
visualization_msgs::MarkerArray makeMarkers(const Scene& scene);

class ViewPublisher {
 public:
  // Advertises /tf (under the global name, as tf2_ros does) and `markers_topic` (latched,
  // relative to nh), and publishes the markers. rate: TF messages per wall second at most (<= 0:
  // every call publishes).
  ViewPublisher(ros::NodeHandle& nh, const mjModel* model, const std::string& markers_topic, double rate,
                const std::string& world_frame = "world");

  // Publishes the TF of qpos stamped `stamp` if someone listens and the rate allows it.
  // Returns whether it published.
  bool publish(const double* qpos, const ros::Time& stamp);
  // The same, ignoring the rate (a reset or a set_state: a new pose the viewer must see).
  bool publishNow(const double* qpos, const ros::Time& stamp);

  const Scene& scene() const { return scene_; }
  uint32_t tfSubscribers() const { return tf_pub_.getNumSubscribers(); }
  size_t published() const { return published_; }

 private:
  Scene scene_;
  ros::Publisher tf_pub_, markers_pub_;
  tf2_msgs::TFMessage tf_;
  visualization_msgs::MarkerArray markers_;
  double period_;
  ros::WallTime last_, last_markers_;
  size_t published_ = 0;
};

// The env server's hook: a ViewPublisher of one slot, or nothing when viewing is off.
class SlotView {
 public:
  // nullptr when config.enabled() is false.
  static std::unique_ptr<SlotView> create(ros::NodeHandle& pnh, const ViewConfig& config, const EnvSlot& env);
  // After a step of `slot` (throttled) / a reset or set_state of it (always).
  void onStep(int slot, const EnvSlot& env, const ros::Time& stamp) {
    if (slot == slot_) view_.publish(env.data()->qpos, stamp);
  }
  void onNewState(int slot, const EnvSlot& env) {
    if (slot == slot_) view_.publishNow(env.data()->qpos, ros::Time::now());
  }

 private:
  SlotView(ros::NodeHandle& pnh, const ViewConfig& config, const EnvSlot& env);
  int slot_;
  ViewPublisher view_;
};

}  // namespace cemsac::env
