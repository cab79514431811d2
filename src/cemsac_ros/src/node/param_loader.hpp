// Loads a TrainerConfig from the node's private ROS parameters (one per TrainerConfig key, as
// the YAML files in config/ set them) through the strict reader of cemsac_common, which checks
// each type and names the parameter. Kept apart from the config struct, which knows nothing of ROS.
#pragma once

#include <cemsac_common/param_reader.hpp>

#include "cemsac/algo/config.hpp"

namespace cemsac::node {

// Starts from TrainerConfig::defaults(~algo, ~profile), then applies every parameter that is
// set, then validates. Throws std::invalid_argument naming the parameter on a wrong type or
// value. Every key it reads is recorded in `params`: the caller's params.rejectUnknown(), after
// its own keys, refuses a private parameter that is neither (a typo would be silently ignored).
algo::TrainerConfig loadTrainerConfig(common::ParamReader& params);

}  // namespace cemsac::node
