// env_server: serves one Gym MuJoCo task over ROS. See env_server_node.hpp.
#include <ros/ros.h>

#include "env_server_node.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "env_server");
  ros::NodeHandle pnh("~");
  try {
    cemsac::env::setWarningSink([](const std::string& msg) { ROS_WARN_THROTTLE(1.0, "%s", msg.c_str()); });
    const auto config = cemsac::env::EnvServerConfig::fromParameters(pnh);
    cemsac::env::EnvServerNode node(pnh, config);
    node.advertise();
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("env_server: %s", e.what());
    return 1;
  }
  return 0;
}
