#include "run_files.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace cemsac::node {
namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool fileExists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

// Nanoseconds, so that two checkpoints written within a second still order.
long long mtimeNs(const std::string& p) {
  struct stat st;
  if (stat(p.c_str(), &st) != 0) return -1;
  return static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
}

}  // namespace

std::string defaultRunDir() {
  if (const char* h = std::getenv("ROS_HOME")) return std::string(h) + "/cemsac";
  const char* home = std::getenv("HOME");
  return std::string(home ? home : "/tmp") + "/.ros/cemsac";
}

std::string checkpointBeside(const std::string& bag) {
  return (endsWith(bag, ".bag") ? bag.substr(0, bag.size() - 4) : bag) + ".ckpt";
}

std::string keptCheckpointDir(const std::string& checkpoint) {
  return (endsWith(checkpoint, ".ckpt") ? checkpoint.substr(0, checkpoint.size() - 5) : checkpoint) + ".policies";
}

std::string keptCheckpointPath(const std::string& checkpoint, int64_t steps) {
  char name[48];
  std::snprintf(name, sizeof(name), "/steps_%07lld.ckpt", static_cast<long long>(steps));
  return keptCheckpointDir(checkpoint) + name;
}

bool isKeptCheckpoint(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash != std::string::npos && endsWith(path.substr(0, slash), ".policies");
}

void keepCheckpoint(const std::string& checkpoint, int64_t steps) {
  const std::string dir = keptCheckpointDir(checkpoint), kept = keptCheckpointPath(checkpoint, steps);
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    throw std::runtime_error("cannot create " + dir + ": " + std::strerror(errno));
  }
  ::unlink(kept.c_str());  // a kept checkpoint of these steps from before a resume
  if (::link(checkpoint.c_str(), kept.c_str()) == 0) return;
  const int err = errno;
  std::error_code ec;
  std::filesystem::copy_file(checkpoint, kept, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) {
    throw std::runtime_error("cannot keep " + checkpoint + " as " + kept + ": " + std::strerror(err) + ", then " +
                             ec.message());
  }
}

std::vector<std::string> keptCheckpoints(const std::string& checkpoint) {
  std::vector<std::string> out;
  const std::string dir = keptCheckpointDir(checkpoint);
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.rfind("steps_", 0) == 0 && endsWith(name, ".ckpt")) out.push_back(dir + "/" + name);
    }
    closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string lockBeside(const std::string& bag) {
  return (endsWith(bag, ".bag") ? bag.substr(0, bag.size() - 4) : bag) + ".lock";
}

RunLock::RunLock(const std::string& lock_path, const std::string& what) {
  fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error("cannot create the lock file " + lock_path + " of " + what + ": " + std::strerror(errno) +
                             " (is its directory writable?)");
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw std::runtime_error("another process is running " + what + " now (it holds " + lock_path +
                               "): stop it first, or give this run another bag:=");
    }
    throw std::runtime_error("cannot lock " + lock_path + ": " + std::strerror(err));
  }
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

namespace {
// a run's file: a regular file (a bag:= of /dev/full, say, is no earlier run)
bool regularFile(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
}  // namespace

std::vector<std::string> existingRunFiles(const std::string& bag, bool record, const std::string& checkpoint) {
  std::vector<std::string> found;
  if (record && regularFile(bag)) found.push_back(bag);
  if (regularFile(checkpoint)) found.push_back(checkpoint);
  if (regularFile(replayLogBeside(checkpoint))) found.push_back(replayLogBeside(checkpoint));
  const size_t kept = keptCheckpoints(checkpoint).size();
  if (kept > 0) found.push_back(keptCheckpointDir(checkpoint) + " (" + std::to_string(kept) + " kept checkpoints)");
  return found;
}

std::string replayLogBeside(const std::string& checkpoint) {
  return (endsWith(checkpoint, ".ckpt") ? checkpoint.substr(0, checkpoint.size() - 5) : checkpoint) + ".replay";
}

std::string findResumeCheckpoint(const std::string& checkpoint, const std::string& bag, const std::string& dir,
                                 const std::string& prefix) {
  std::string path = checkpoint;
  if (path.empty() && !bag.empty()) path = checkpointBeside(bag);
  if (path.empty()) {
    long long newest = -1;
    if (DIR* d = opendir(dir.c_str())) {
      while (dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name.rfind(prefix, 0) != 0 || !endsWith(name, ".ckpt")) continue;
        const std::string full = dir + "/" + name;
        const long long t = mtimeNs(full);
        if (t > newest) {
          newest = t;
          path = full;
        }
      }
      closedir(d);
    }
    if (path.empty()) {
      throw std::invalid_argument("resume:=true but there is no checkpoint of " + prefix + "* in " + dir +
                                  ": name the run with bag:=... (its .ckpt sits beside it) or start without resume");
    }
  }
  if (!fileExists(path)) {
    throw std::invalid_argument("resume:=true but the checkpoint " + path +
                                " does not exist: start the run without resume, or name an existing bag:=");
  }
  if (isKeptCheckpoint(path)) {
    throw std::invalid_argument("resume:=true but " + path +
                                " is a kept checkpoint: its run went on past it, and resuming it would cut the "
                                "run's replay log. Evaluate it (evaluate.launch, policy_node, render_policy), or "
                                "resume the run's own checkpoint (the .ckpt beside its bag)");
  }
  return path;
}

}  // namespace cemsac::node
