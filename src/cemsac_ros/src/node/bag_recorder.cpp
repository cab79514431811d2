#include "bag_recorder.hpp"

#include <rosbag/view.h>

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>

#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>
#include <stdexcept>

#include <cemsac_msgs/LearningCurve.h>
#include <cemsac_msgs/RunConfig.h>

#include "cemsac/util/binary_io.hpp"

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

// A resume refused on what the bag holds (not a failure to read or write it).
class Refused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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

namespace {

// What an append overwrites of a bag: rosbag's append mode reads the index at the end of the
// file, writes the new chunks over it, then a new index, and rewrites the file header record at
// the start. Keeping those bytes lets a failed append (a full disk) put the file back exactly
// as the last commit left it.
struct BagSnapshot {
  bool regular = false;
  off_t size = 0;
  std::string head;  // the version line and the file header record (fixed 4096 bytes of data)
  off_t tail_pos = 0;
  std::string tail;  // from index_pos to the end: connection and chunk-info records
};

constexpr size_t kHeadBytes = 13 + 4 + 4096 + 256;  // "#ROSBAG V2.0\n", the header record, margin

bool preadAll(int fd, std::string& out, size_t n, off_t at) {
  out.resize(n);
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd, &out[done], n - done, at + static_cast<off_t>(done));
    if (r <= 0) {
      if (r < 0 && errno == EINTR) continue;
      out.resize(done);
      return r == 0;
    }
    done += static_cast<size_t>(r);
  }
  return true;
}

// index_pos from the bag's file header record (the first record after the version line).
bool readIndexPos(const std::string& head, uint64_t& index_pos) {
  if (head.size() < 17 || head.compare(0, 13, "#ROSBAG V2.0\n") != 0) return false;
  uint32_t header_len;
  std::memcpy(&header_len, head.data() + 13, 4);
  size_t p = 17;
  const size_t end = p + header_len;
  if (end > head.size()) return false;
  while (p + 4 <= end) {
    uint32_t field_len;
    std::memcpy(&field_len, head.data() + p, 4);
    p += 4;
    if (p + field_len > end) return false;
    const std::string field = head.substr(p, field_len);
    if (field.compare(0, 10, "index_pos=") == 0 && field.size() == 18) {
      std::memcpy(&index_pos, field.data() + 10, 8);
      return true;
    }
    p += field_len;
  }
  return false;
}

BagSnapshot snapshotBag(const std::string& path) {
  BagSnapshot s;
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return s;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return s;
  s.size = st.st_size;
  uint64_t index_pos = 0;
  if (preadAll(fd, s.head, std::min<size_t>(kHeadBytes, static_cast<size_t>(st.st_size)), 0) &&
      readIndexPos(s.head, index_pos) && index_pos <= static_cast<uint64_t>(st.st_size)) {
    s.tail_pos = static_cast<off_t>(index_pos);
    s.regular = preadAll(fd, s.tail, static_cast<size_t>(st.st_size - s.tail_pos), s.tail_pos);
  }
  ::close(fd);
  return s;
}

// Puts the snapshot's bytes back and cuts the file to its old size; false if it could not.
bool restoreBag(const std::string& path, const BagSnapshot& s) {
  if (!s.regular) return false;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return false;
  // the blocks below the old size were allocated before the append: rewriting them needs no
  // new space, so this works on the full disk that made the append fail
  bool ok = ::pwrite(fd, s.tail.data(), s.tail.size(), s.tail_pos) == static_cast<ssize_t>(s.tail.size()) &&
            ::pwrite(fd, s.head.data(), s.head.size(), 0) == static_cast<ssize_t>(s.head.size()) &&
            ::ftruncate(fd, s.size) == 0 && ::fsync(fd) == 0;
  ok = ::close(fd) == 0 && ok;
  return ok;
}

// After a failed write, the rosbag::Bag still holds the file open with unwritten data, and its
// destructor would write the index again: that throws from a destructor (std::terminate, the
// SIGABRT seen on a full disk), and any buffered bytes flushed later (at exit) would land on
// top of the restored file. So the bag's descriptor is pointed at /dev/null, and the Bag is
// never destroyed (see write()).
void detachBagFile(const std::string& path, const std::set<int>& fds_before) {
  char want[PATH_MAX];
  if (!::realpath(path.c_str(), want)) return;
  DIR* d = ::opendir("/proc/self/fd");
  if (!d) return;
  std::vector<int> targets;
  while (dirent* e = ::readdir(d)) {
    const int fd = std::atoi(e->d_name);
    if (fd <= 2 || fds_before.count(fd)) continue;
    char link[PATH_MAX];
    const std::string p = std::string("/proc/self/fd/") + e->d_name;
    const ssize_t n = ::readlink(p.c_str(), link, sizeof(link) - 1);
    if (n <= 0) continue;
    link[n] = 0;
    if (std::strcmp(link, want) == 0) targets.push_back(fd);
  }
  ::closedir(d);
  const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null_fd < 0) return;
  for (int fd : targets) ::dup2(null_fd, fd);
  ::close(null_fd);
}

std::set<int> openFds() {
  std::set<int> fds;
  if (DIR* d = ::opendir("/proc/self/fd")) {
    while (dirent* e = ::readdir(d)) {
      if (e->d_name[0] != '.') fds.insert(std::atoi(e->d_name));
    }
    ::closedir(d);
  }
  return fds;
}

}  // namespace

void BagRecorder::write(bool append, const std::function<void(rosbag::Bag&)>& fill, const char* what) {
  const BagSnapshot snap = append ? snapshotBag(path_) : BagSnapshot();
  const std::set<int> fds_before = openFds();
  std::unique_ptr<rosbag::Bag> bag(new rosbag::Bag);
  try {
    errno = 0;
    bag->open(path_, append ? rosbag::bagmode::Append : rosbag::bagmode::Write);
    fill(*bag);
    bag->close();
  } catch (const std::exception& e) {
    const int err = errno;
    detachBagFile(path_, fds_before);
    // the failed Bag is leaked on purpose: its destructor would try to write the index again
    // and throw from a destructor (std::terminate); whatever it still has buffered goes to
    // /dev/null at exit. This happens once, on the way out of a failing run.
    bag.release();
    std::string kept;
    if (append) {
      kept = restoreBag(path_, snap) ? "; the bag keeps every generation committed before"
                                     : "; the bag could not be put back as it was: `rosbag reindex` it";
    }
    throw std::runtime_error(std::string("cannot ") + what + " the run bag " + path_ + ": " +
                             util::io::ioCause(path_, err) + " (" + e.what() + ")" + kept);
  }
}

BagRecorder::BagRecorder(const std::string& path) : path_(path) {
  makeParentDirectories(path_);
  write(
      false, [](rosbag::Bag&) {}, "create");
  exists_ = true;
}

void BagRecorder::commit() {
  if (pending_.empty()) return;
  write(
      exists_,
      [this](rosbag::Bag& bag) {
        for (auto& w : pending_) w(bag);
      },
      "write");
  exists_ = true;
  pending_.clear();
}

BagRecorder BagRecorder::resume(const std::string& path, const ros::Time& cutoff, const Expected& expected) {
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
      source = reindex_dir + "/" + path.substr(path.rfind('/') + 1);
      // the workspace's reindex (cemsac_analysis/reindex.py, the one the tools use): it keeps
      // every complete chunk of a bag cut inside its index, where `rosbag reindex` drops the
      // last chunk or all of them; rosbag's own only when that module is not installed
      const std::string cmd =
          "/usr/bin/python3 -c 'import sys; from cemsac_analysis.reindex import reindexed_copy; "
          "reindexed_copy(sys.argv[1], sys.argv[2])' " +
          shellQuote(path) + " " + shellQuote(source) + " > /dev/null 2>&1 || rosbag reindex --output-dir " +
          shellQuote(reindex_dir) + " " + shellQuote(path) + " > /dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) {
        throw std::runtime_error("the run bag " + path +
                                 " is damaged and could not be reindexed (rosrun cemsac_ros run_outcome --repair " +
                                 path + " says why)");
      }
    }
  }
  const std::string fresh = path + ".resume.tmp";
  const std::set<int> fds_before = openFds();
  // owned outside the try: a failed Bag must be detached before its destructor runs (see
  // detachBagFile)
  auto in = std::make_unique<rosbag::Bag>();
  auto out = std::make_unique<rosbag::Bag>();
  try {
    errno = 0;
    in->open(source, rosbag::bagmode::Read);
    out->open(fresh, rosbag::bagmode::Write);
    rosbag::View view(*in);
    std::string bag_run;
    std::vector<int64_t> bag_steps;
    for (const rosbag::MessageInstance& m : view) {
      if (m.getTime() > cutoff) continue;
      if (m.getTopic() == "/cemsac/config" && bag_run.empty()) {
        if (auto c = m.instantiate<cemsac_msgs::RunConfig>()) bag_run = c->run_id;
      } else if (m.getTopic() == "/cemsac/learning_curve") {
        if (auto c = m.instantiate<cemsac_msgs::LearningCurve>())
          bag_steps.push_back(static_cast<int64_t>(c->total_steps));
      }
      out->write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    }
    out->close();
    in->close();
    // the bag and the checkpoint must be of one run, and the bag must hold all the checkpoint does
    if (bag_run != expected.run_id) {
      throw Refused("the run bag " + path + " is of the run " +
                    (bag_run.empty() ? "(none: no /cemsac/config)" : bag_run) + " but its checkpoint is of the run " +
                    expected.run_id +
                    ": a bag, its .ckpt and its .replay must be one run's; put that run's own files together, or "
                    "start afresh with overwrite:=true");
    }
    if (bag_steps != expected.curve_steps) {
      char what[256];
      std::snprintf(what, sizeof(what),
                    "holds %zu learning-curve point(s) (up to %ld counted steps) where its checkpoint holds %zu (up "
                    "to %ld)",
                    bag_steps.size(), static_cast<long>(bag_steps.empty() ? 0 : bag_steps.back()),
                    expected.curve_steps.size(),
                    static_cast<long>(expected.curve_steps.empty() ? 0 : expected.curve_steps.back()));
      throw Refused("the run bag " + path + " " + what +
                    ": it is not the bag this checkpoint was written with (an older or a changed copy put back?); "
                    "put the run's own bag back, or start afresh with overwrite:=true");
    }
  } catch (const Refused& e) {
    detachBagFile(fresh, fds_before);
    out.release();
    in.release();
    std::remove(fresh.c_str());
    if (!reindex_dir.empty()) {
      std::remove(source.c_str());
      rmdir(reindex_dir.c_str());
    }
    throw std::runtime_error(e.what());
  } catch (const std::exception& e) {
    const int err = errno;
    detachBagFile(fresh, fds_before);
    out.release();  // leaked on purpose, as in write()
    in.release();
    std::remove(fresh.c_str());
    throw std::runtime_error("cannot rebuild the run bag " + path + " for resuming: " + util::io::ioCause(fresh, err) +
                             " (" + e.what() + "); the bag is unchanged");
  }
  if (!reindex_dir.empty()) {
    std::remove(source.c_str());
    rmdir(reindex_dir.c_str());
  }
  if (std::rename(path.c_str(), (path + ".before-resume").c_str()) != 0 ||
      std::rename(fresh.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot replace " + path + " with its rebuilt copy: " + std::strerror(errno));
  }
  BagRecorder r;
  r.path_ = path;
  r.exists_ = true;
  return r;
}

}  // namespace cemsac::node
