#include "run_files.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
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
  return path;
}

}  // namespace cemsac::node
