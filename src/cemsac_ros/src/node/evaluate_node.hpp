// cemsac_evaluate: runs a trained policy from a run's checkpoint in the env server for N
// deterministic episodes, records the env server's ~state and ~episode topics of those
// episodes in a bag, and prints the returns. Started by evaluate.launch.
//
// Parameters (private): checkpoint (required), env_server (/env), env (expected task id),
// policy (mean | elite | actor; default mean), episodes (10), bag (default: the checkpoint's
// path with _eval_POLICY.bag), record (true), connect_timeout (60 s, 0..86400), realtime
// (false: step no faster than the task's dt, for watching in rviz). Read strictly
// (cemsac_common/param_reader.hpp): a wrong type, a value out of range or an unknown key stops
// the node at start.
// Exit codes: 0 done; 1 a bad parameter, a checkpoint that does not fit, or no env server.
#pragma once

#include <ros/node_handle.h>

namespace cemsac::node {

// Runs the evaluation the private parameters above describe; returns the exit code (0 done).
// Throws std::exception for a bad parameter, a checkpoint that does not fit or no env server.
int runEvaluation(ros::NodeHandle& pnh);

}  // namespace cemsac::node
