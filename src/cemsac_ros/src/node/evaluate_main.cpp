// cemsac_evaluate: a trained policy in the env server (src/node/evaluate_node.hpp).
#include <ros/ros.h>

#include <cstdio>
#include <exception>

#include "evaluate_node.hpp"

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line by line under roslaunch too
  ros::init(argc, argv, "cemsac_evaluate");
  ros::NodeHandle pnh("~");
  int rc = 0;
  try {
    rc = cemsac::node::runEvaluation(pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("cemsac_evaluate: %s", e.what());
    rc = 1;
  }
  ros::shutdown();
  return rc;
}
