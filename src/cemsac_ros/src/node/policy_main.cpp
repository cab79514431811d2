// policy_node: a trained policy from a run's checkpoint, served on ~act and ~observation ->
// ~action (src/node/policy_node.hpp, docs/deploy.md).
#include <ros/ros.h>

#include <cstdio>
#include <exception>

#include "policy_node.hpp"

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line by line under roslaunch too
  ros::init(argc, argv, "policy_node");
  ros::NodeHandle pnh("~");
  try {
    cemsac::node::PolicyNode node(pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("policy_node: %s", e.what());
    ros::shutdown();
    return 1;
  }
  return 0;
}
