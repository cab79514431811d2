// Loads a TrainerConfig from the node's private ROS parameters (one per TrainerConfig key, as
// the YAML files in config/ set them), with type checks and messages that name the parameter.
// Kept apart from the config struct, which knows nothing of ROS.
#pragma once

#include <ros/ros.h>

#include <set>
#include <string>

#include "cemsac/algo/config.hpp"

namespace cemsac::node {

// Starts from TrainerConfig::defaults(~algo, ~profile), then applies every parameter that is
// set, then validates. Throws std::invalid_argument naming the parameter on a wrong type or
// value, and on a private parameter that is neither a TrainerConfig key nor in node_keys (a
// typo would otherwise be silently ignored).
algo::TrainerConfig loadTrainerConfig(const ros::NodeHandle& pnh, const std::set<std::string>& node_keys);

}  // namespace cemsac::node
