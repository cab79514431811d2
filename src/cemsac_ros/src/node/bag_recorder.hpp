// The run bag, written with the C++ rosbag API so that it survives any kill.
//
// Messages are buffered during a generation and written at its end by commit(), which opens
// the bag in append mode, writes, and closes it again. Between commits the file on disk is a
// complete, indexed bag holding every finished generation; a SIGKILL during the few
// milliseconds of a commit leaves at worst an unindexed tail that resume reindexes on a copy
// (cemsac_analysis/reindex.py; `rosrun cemsac_ros run_outcome --repair` by hand).
// A resumed run rebuilds the bag: the messages up to the checkpoint's time are copied into a
// fresh bag (the old file is kept as <bag>.before-resume), and recording goes on there.
#pragma once

#include <cstdint>

#include <ros/time.h>
#include <rosbag/bag.h>

#include <functional>
#include <string>
#include <vector>

namespace cemsac::node {

class BagRecorder {
 public:
  // Starts a new bag at path (parent directories are created). Throws std::runtime_error.
  explicit BagRecorder(const std::string& path);
  // What the checkpoint a run resumes from says the bag must hold: the run's id (its
  // /cemsac/config) and the learning curve up to the checkpoint (the counted steps of each
  // point, generation by generation).
  struct Expected {
    std::string run_id;
    std::vector<int64_t> curve_steps;
  };
  // Continues the bag at path: keeps its messages stamped at or before `cutoff`, drops the rest
  // (the generation a kill interrupted, and its end marker). Reindexes a copy first if the bag
  // was left unindexed. Refuses (std::runtime_error naming both files' contents and the fix,
  // the bag unchanged) a bag of another run, or one that lacks part of what the checkpoint holds
  // (an older copy put back). Throws std::runtime_error with the path and what failed.
  static BagRecorder resume(const std::string& path, const ros::Time& cutoff, const Expected& expected);

  template <class M>
  void add(const std::string& topic, const ros::Time& stamp, const M& msg) {
    pending_.push_back([topic, stamp, msg](rosbag::Bag& bag) { bag.write(topic, stamp, msg); });
  }
  // Writes the pending messages and closes the bag (it is complete on disk afterwards). If the
  // write fails (a full disk), the file is put back exactly as the previous commit left it and
  // std::runtime_error names the bag and the cause; the pending messages stay pending.
  void commit();
  // Forgets the pending messages (an interrupted generation).
  void discardPending() { pending_.clear(); }
  const std::string& path() const { return path_; }
  size_t pending() const { return pending_.size(); }

 private:
  BagRecorder() = default;
  // Opens the bag (append or new), runs fill, closes it; on failure restores and throws.
  void write(bool append, const std::function<void(rosbag::Bag&)>& fill, const char* what);
  std::string path_;
  bool exists_ = false;
  std::vector<std::function<void(rosbag::Bag&)>> pending_;
};

// mkdir -p of a file's parent directory; throws std::runtime_error.
void makeParentDirectories(const std::string& file);

}  // namespace cemsac::node
