// The checkpoint file of a run: a node header (run id, bag path, the ROS time of the bag commit
// that the checkpoint matches), the trainer's own checkpoint (algo::Trainer::save), and a
// trailer with the length and CRC-32C of everything before it.
// Written atomically (a crash leaves the previous checkpoint, never a torn one); verified whole
// before any of it is loaded, so a damaged file (a flipped byte anywhere, a truncated copy) is
// refused with a message instead of resuming into a different run.
//
// Layout: "CSNODE" magic, uint32 format version (3), run id, bag path, stamp (sec, nsec), the
// env's spec (uint8 present; env id, observation and action sizes, the action box, the episode
// limit, dt, contact forces), the trainer's stream; then "CSCKEND" magic (8 bytes), uint64 length
// of what precedes the trailer, uint32 CRC-32C of it. Version 2 (before the spec) is still read:
// its spec is absent.
//
// Why the spec: a policy acts in its task's action box, which the trainer's own stream does not
// hold; with it a checkpoint is a deployable policy on its own (policy_node needs no env server).
#pragma once

#include <ros/time.h>

#include <fstream>
#include <functional>
#include <ostream>
#include <string>

#include "cemsac/env/env.hpp"

namespace cemsac::node {

struct CheckpointHeader {
  std::string run_id;
  std::string bag_path;
  ros::Time bag_stamp;  // messages of the bag up to this time belong to the checkpoint's state
  // The spec of the env the run trained on (num_slots is not kept: 1 on reading); absent in a
  // version-2 file and where the writer had none (has_spec false).
  bool has_spec = false;
  algo::EnvSpec spec;
  uint32_t format_version = 0;  // as read
};

// Writes header + body(os) + trailer to path atomically; throws std::runtime_error naming the
// file and the cause (for a full disk, "no space left on the device"); no temporary file is left.
void writeCheckpoint(const std::string& path, const CheckpointHeader& header,
                     const std::function<void(std::ostream&)>& body);

// An opened, verified checkpoint: the header read, `stream` positioned at the trainer's
// checkpoint. Call finish() after the trainer loaded, to check that it read the body exactly.
struct CheckpointReader {
  CheckpointHeader header;
  std::ifstream stream;
  std::string path;
  uint64_t body_end = 0;
  void finish();
};

// Opens path, verifies its length and checksum, reads the header. Throws std::runtime_error
// naming the file and what is wrong: missing, not a checkpoint, an older format, truncated,
// damaged (checksum mismatch).
void openCheckpoint(const std::string& path, CheckpointReader& reader);

}  // namespace cemsac::node
