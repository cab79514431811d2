// The replay buffer's append-only log on disk: what a checkpoint writes of the buffer, so that
// the cost of a checkpoint follows what changed, not what exists.
//
// A full 1e6-transition buffer is 106 MB for Hopper-v3 and 3.1 GB for Humanoid-v3; writing it
// every generation dominated a long run's checkpoints. Instead, each checkpoint appends one
// segment holding the transitions added since the previous one (numbered by
// ReplayBuffer::added()), checksummed and fsync'ed before the checkpoint that names it is
// written. The checkpoint records how many bytes of the log are valid (ReplayLogState), so:
//  - a crash during an append leaves a torn tail beyond the valid bytes: restore() ignores it,
//    the next append() truncates it away;
//  - a crash after the append but before the checkpoint's rename leaves a whole segment the
//    (previous) checkpoint does not name: it is dropped the same way, and the resumed run adds
//    those transitions again, exactly as the uninterrupted run did;
//  - a segment damaged inside the valid bytes fails its CRC-32C and restore() refuses the log.
// Restoring replays the segments in order into the ring (transition g goes to slot
// g % capacity), which reproduces the live buffer exactly, wrap-around included.
//
// Segment layout (little-endian): magic "CSRSEG\0\0", uint32 version, int32 obs_dim, int32
// act_dim, uint64 log id, int64 first, int64 count, uint32 header CRC; then count rows of obs,
// act, reward, next_obs (float32) and the terminated, truncated flags (uint8), each array whole;
// then the CRC-32C of the segment's header and data. The log grows with every transition ever
// stored (about the budget's worth); a run whose budget is many times the capacity could
// compact it, which this version does not do.
#pragma once

#include <cstdint>
#include <string>

#include "cemsac/rl/replay_buffer.hpp"

namespace cemsac::rl {

// What a checkpoint records of the log.
struct ReplayLogState {
  uint64_t valid_bytes = 0;  // the log's first valid_bytes bytes are whole, named segments
  uint64_t segments = 0;     // how many segments they hold
  int64_t added = 0;         // ReplayBuffer::added() when the last segment was written
  int64_t written = 0;       // ReplayBuffer::highWater() then: where the last segment ends
};

struct ReplayRestoreReport {
  uint64_t segments = 0;
  uint64_t dropped_tail_bytes = 0;  // bytes past the valid ones (a torn or unnamed segment)
};

class ReplayLog {
 public:
  // path: the log file (created by the first append). id: a number that ties the log to its run
  // (a log of another run is refused even where its checksums are fine).
  ReplayLog(std::string path, uint64_t id);
  const std::string& path() const { return path_; }

  // Appends the slots written since the previous append, i.e. transitions previous.added ..
  // buffer.highWater() - 1 (at most capacity of them: older ones are no longer in the ring),
  // as they are in the ring now, as one segment after the first
  // previous.valid_bytes bytes of the file (anything beyond is cut off first), fsync'ed.
  // Returns the new state (previous itself when nothing was added). On an I/O error the file is
  // cut back to previous.valid_bytes and std::runtime_error names the file and the cause.
  ReplayLogState append(const ReplayBuffer& buffer, const ReplayLogState& previous) const;

  // Rebuilds buffer from the first state.valid_bytes bytes of the log, verifying every
  // segment's checksum, dimensions and id before its transitions count. Throws
  // std::runtime_error naming the file, the segment and what is wrong (the buffer is left empty).
  ReplayRestoreReport restore(ReplayBuffer& buffer, const ReplayLogState& state) const;

 private:
  std::string path_;
  uint64_t id_;
};

}  // namespace cemsac::rl
