#include "bag_recorder.hpp"

#include <rosbag/view.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace cemsac::node {
namespace {

bool fileExists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void makeParentDirectories(const std::string& file) {
  const size_t slash = file.rfind('/');
  if (slash == std::string::npos || slash == 0) return;
  const std::string dir = file.substr(0, slash);
  std::string partial;
  size_t pos = 0;
  while (pos != std::string::npos) {
    pos = dir.find('/', pos + 1);
    partial = dir.substr(0, pos);
    if (partial.empty()) continue;
    if (mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
      throw std::runtime_error("cannot create directory " + partial + ": " + std::strerror(errno));
    }
  }
}

BagRecorder::BagRecorder(const std::string& path) : path_(path) {
  makeParentDirectories(path_);
  rosbag::Bag bag;
  try {
    bag.open(path_, rosbag::bagmode::Write);
    bag.close();
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot create the run bag " + path_ + ": " + e.what());
  }
  exists_ = true;
}

void BagRecorder::commit() {
  if (pending_.empty()) return;
  rosbag::Bag bag;
  try {
    bag.open(path_, exists_ ? rosbag::bagmode::Append : rosbag::bagmode::Write);
    for (auto& write : pending_) write(bag);
    bag.close();
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot write the run bag " + path_ + ": " + e.what());
  }
  exists_ = true;
  pending_.clear();
}

BagRecorder BagRecorder::resume(const std::string& path, const ros::Time& cutoff) {
  if (!fileExists(path)) {
    // the bag is gone (deleted, or record was off): start a new one
    return BagRecorder(path);
  }
  std::string source = path;
  std::string reindex_dir;
  {
    rosbag::Bag probe;
    try {
      probe.open(path, rosbag::bagmode::Read);
      probe.close();
    } catch (const rosbag::BagException&) {
      // killed during a commit: reindex a copy (rosbag reindex --output-dir keeps the original)
      char tmpl[] = "/tmp/cemsac_reindex_XXXXXX";
      if (!mkdtemp(tmpl)) throw std::runtime_error("cannot create a temporary directory to reindex " + path);
      reindex_dir = tmpl;
      const std::string cmd = "rosbag reindex --output-dir " + shellQuote(reindex_dir) + " " + shellQuote(path) +
                              " > /dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) {
        throw std::runtime_error("the run bag " + path + " is damaged and `rosbag reindex` could not repair it");
      }
      source = reindex_dir + "/" + path.substr(path.rfind('/') + 1);
    }
  }
  const std::string fresh = path + ".resume.tmp";
  try {
    rosbag::Bag in, out;
    in.open(source, rosbag::bagmode::Read);
    out.open(fresh, rosbag::bagmode::Write);
    rosbag::View view(in);
    for (const rosbag::MessageInstance& m : view) {
      if (m.getTime() <= cutoff) out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    }
    out.close();
    in.close();
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot rebuild the run bag " + path + " for resuming: " + e.what());
  }
  if (!reindex_dir.empty()) {
    std::remove(source.c_str());
    rmdir(reindex_dir.c_str());
  }
  if (std::rename(path.c_str(), (path + ".before-resume").c_str()) != 0 || std::rename(fresh.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot replace " + path + " with its rebuilt copy: " + std::strerror(errno));
  }
  BagRecorder r;
  r.path_ = path;
  r.exists_ = true;
  return r;
}

}  // namespace cemsac::node
