// The checkpoint file of a run: a node header (run id, bag path, the ROS time of the bag commit
// that the checkpoint matches) followed by the trainer's own checkpoint (algo::Trainer::save).
// Written atomically (a crash leaves the previous checkpoint, never a torn one).
#pragma once

#include <ros/time.h>

#include <functional>
#include <istream>
#include <ostream>
#include <string>

namespace cemsac::node {

struct CheckpointHeader {
  std::string run_id;
  std::string bag_path;
  ros::Time bag_stamp;  // messages of the bag up to this time belong to the checkpoint's state
};

// Writes header + body(os) to path atomically; throws std::runtime_error.
void writeCheckpoint(const std::string& path, const CheckpointHeader& header,
                     const std::function<void(std::ostream&)>& body);
// Reads the header and leaves the stream at the trainer's checkpoint; throws std::runtime_error
// naming the file when it is not a checkpoint.
CheckpointHeader readCheckpointHeader(std::istream& is, const std::string& path);

}  // namespace cemsac::node
