// state_view: replays recorded states in rviz. Subscribes to EnvState messages (a bag's
// /env/state under `rosbag play`), places the task's model at each recorded qpos by forward
// kinematics (no stepping) and publishes the same TF and markers as the env server's live view
// (view_publisher.hpp), stamped with the recorded stamps.
//
// Parameters (private): env (task id; default: the env_id of the bag's /cemsac/config), bag (the
// bag being played, to read that id from), state_topic (/env/state), slot (the env slot to show,
// 0), world_frame (world). Topics: /tf, ~view_markers (latched).
// A parameter of the wrong type or an unknown one stops the node (cemsac_common/param_reader.hpp).
// Exit codes: 0 on shutdown; 1 on a bad parameter or when the task cannot be known or loaded.
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cstdint>

#include <cemsac_msgs/EnvState.h>
#include <cemsac_msgs/RunConfig.h>
#include <cemsac_common/ros_param_source.hpp>

#include "mujoco_env_server/task.hpp"
#include "view_publisher.hpp"

namespace {

using namespace cemsac::env;

// The task a bag was recorded with: its /cemsac/config message (run bags and evaluate.launch's
// bags start with one).
std::string taskOfBag(const std::string& path) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw std::invalid_argument("bag " + path + " cannot be read (" + e.what() + "): give an existing bag");
  }
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/cemsac/evaluated_run", "/cemsac/config"}));
  for (const rosbag::MessageInstance& m : view) {
    auto c = m.instantiate<cemsac_msgs::RunConfig>();
    if (c && !c->env_id.empty()) return c->env_id;
  }
  throw std::invalid_argument("bag " + path +
                              " has no /cemsac/evaluated_run or /cemsac/config message naming its task: give the task, "
                              "for example env:=Hopper-v3");
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "state_view");
  ros::NodeHandle pnh("~"), nh;
  try {
    setWarningSink([](const std::string& msg) { ROS_WARN_THROTTLE(1.0, "%s", msg.c_str()); });
    cemsac::common::ParamReader params =
        cemsac::common::rosParamReader(pnh, "state_view", "`roslaunch cemsac_ros replay.launch --ros-args`");
    std::string env_id = params.text("env", "the task id; \"\": the one the bag names").value_or("");
    const std::string bag = params.text("bag", "the bag being played, to read its task from").value_or("");
    const std::string topic = params.text("state_topic", "the EnvState topic to show").value_or("/env/state");
    const int64_t slot = cemsac::common::checkAtLeast<int64_t>(
        "slot", params.integer("slot", "the env slot to show (the env_index of its states)").value_or(0), 0);
    const std::string world = params.text("world_frame", "the TF frame of the world").value_or("world");
    params.rejectUnknown();
    if (env_id.empty()) {
      if (bag.empty())
        throw std::invalid_argument(
            "parameter ~env (a task id) or ~bag (a bag naming its task in /cemsac/evaluated_run or /cemsac/config) is "
            "required");
      env_id = taskOfBag(bag);
    }
    const LoadedTask task = loadTask(env_id);  // throws with the list of valid ids
    const mjModel* m = task.model.get();
    ViewPublisher view(pnh, m, "view_markers", 0.0, world);
    bool warned = false;
    size_t shown = 0;
    // listen to the states only once someone (rviz) listens to the TF: rosbag play
    // --wait-for-subscribers then starts when no replayed pose can be lost to a late connection
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30);
    while (ros::ok() && view.tfSubscribers() == 0 && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
    ros::WallDuration(0.2).sleep();
    ros::Subscriber sub =
        nh.subscribe<cemsac_msgs::EnvState>(topic, 1000, [&](const cemsac_msgs::EnvState::ConstPtr& s) {
          if (static_cast<int64_t>(s->env_index) != slot) return;
          if (s->qpos.size() != static_cast<size_t>(m->nq)) {
            if (!warned) {
              ROS_ERROR(
                  "state_view: a state on %s has %zu qpos values but %s has nq=%d: the bag is of another task "
                  "(give env:=) or was recorded before states carried qpos",
                  topic.c_str(), s->qpos.size(), env_id.c_str(), m->nq);
            }
            warned = true;
            return;
          }
          // publish() is not throttled here (rate 0) but skips the work while nobody listens
          if (view.publish(s->qpos.data(), s->header.stamp)) ++shown;
        });
    ROS_INFO("state_view: %s, slot %ld of %s: TF of %zu bodies, %zu geoms on %s", env_id.c_str(),
             static_cast<long>(slot), topic.c_str(), view.scene().bodies().size(), view.scene().geoms().size(),
             pnh.resolveName("view_markers").c_str());
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("state_view: %s", e.what());
    return 1;
  }
  return 0;
}
