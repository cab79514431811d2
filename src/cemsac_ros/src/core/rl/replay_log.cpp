#include "cemsac/rl/replay_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/checksum.hpp"

namespace cemsac::rl {
namespace {

constexpr char kMagic[8] = {'C', 'S', 'R', 'S', 'E', 'G', 0, 0};
constexpr uint32_t kVersion = 1;

#pragma pack(push, 1)
struct SegmentHeader {
  char magic[8];
  uint32_t version;
  int32_t obs_dim, act_dim;
  uint64_t id;
  int64_t first, count;
  uint32_t header_crc;  // of the fields above
};
#pragma pack(pop)
static_assert(sizeof(SegmentHeader) == 48, "the segment header is 48 bytes on disk");

uint32_t headerCrc(const SegmentHeader& h) { return util::io::crc32c(0, &h, offsetof(SegmentHeader, header_crc)); }

// Bytes of a segment's data (without header and trailing CRC) for count transitions.
uint64_t dataBytes(int64_t count, int obs, int act) {
  return static_cast<uint64_t>(count) * (4ull * (2 * obs + act + 1) + 2);
}

// An fd that closes itself.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// Writes all of data, updating crc; returns errno on failure, 0 on success.
int writeAll(int fd, const void* data, size_t n, uint32_t& crc) {
  const char* p = static_cast<const char*>(data);
  crc = util::io::crc32c(crc, data, n);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return ENOSPC;
    p += w;
    n -= static_cast<size_t>(w);
  }
  return 0;
}

// Reads exactly n bytes; false at end of file or on an error (err set).
bool readAll(int fd, void* data, size_t n, int& err) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0) {
      if (errno == EINTR) continue;
      err = errno;
      return false;
    }
    if (r == 0) {
      err = 0;
      return false;
    }
    p += r;
    n -= static_cast<size_t>(r);
  }
  return true;
}

// The rows [first, first + count) of a ring of capacity slots as at most two contiguous slot
// ranges: (slot, rows) pairs.
struct Ranges {
  int64_t slot[2];
  int64_t rows[2];
  int n;
};
Ranges ringRanges(int64_t first, int64_t count, int64_t capacity) {
  Ranges r{};
  const int64_t s0 = first % capacity;
  const int64_t a = std::min(count, capacity - s0);
  r.slot[0] = s0;
  r.rows[0] = a;
  r.n = 1;
  if (count > a) {
    r.slot[1] = 0;
    r.rows[1] = count - a;
    r.n = 2;
  }
  return r;
}

}  // namespace

ReplayLog::ReplayLog(std::string path, uint64_t id) : path_(std::move(path)), id_(id) {}

ReplayLogState ReplayLog::append(const ReplayBuffer& buffer, const ReplayLogState& previous) const {
  const int64_t added = buffer.added(), high = buffer.highWater();
  if (added < previous.added) {
    throw std::logic_error("ReplayLog::append: the buffer holds " + std::to_string(added) +
                           " transitions, fewer than the log's " + std::to_string(previous.added) +
                           " (a rewind past a checkpoint)");
  }
  if (added == previous.added && high == previous.written) return previous;
  const int obs = buffer.obsDim(), act = buffer.actDim();
  const int64_t cap = buffer.capacity();
  // every slot written since the previous append: transitions previous.added .. high - 1 (a
  // rewind since then leaves forgotten ones above added() in the ring, which the live buffer
  // may still sample); older ones have left the ring
  const int64_t first = std::max(previous.added, high - cap);
  const int64_t count = high - first;
  if (count <= 0) {
    ReplayLogState same = previous;
    same.added = added;
    return same;
  }

  Fd f;
  f.fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (f.fd < 0) {
    throw std::runtime_error("cannot open the replay log " + path_ + ": " + util::io::ioCause(path_, errno));
  }
  auto fail = [&](int err, const char* what) {
    // cut the file back to what the last checkpoint names; keep the first error's cause
    if (::ftruncate(f.fd, static_cast<off_t>(previous.valid_bytes)) != 0) {
    }
    throw std::runtime_error(std::string("cannot ") + what + " the replay log " + path_ + ": " +
                             util::io::ioCause(path_, err) + "; the last checkpoint and its log are kept");
  };
  // a torn tail of an earlier attempt, or a segment no checkpoint names, goes first
  if (::ftruncate(f.fd, static_cast<off_t>(previous.valid_bytes)) != 0) fail(errno, "truncate");
  if (::lseek(f.fd, static_cast<off_t>(previous.valid_bytes), SEEK_SET) < 0) fail(errno, "seek in");

  SegmentHeader h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kVersion;
  h.obs_dim = obs;
  h.act_dim = act;
  h.id = id_;
  h.first = first;
  h.count = count;
  h.header_crc = headerCrc(h);
  uint32_t crc = 0;
  if (int e = writeAll(f.fd, &h, sizeof(h), crc)) fail(e, "append to");
  const Ranges r = ringRanges(first, count, cap);
  // each array whole, in the order the header documents
  auto writeRows = [&](const auto* base, int width) {
    using T = std::remove_const_t<std::remove_pointer_t<decltype(base)>>;
    for (int k = 0; k < r.n; ++k) {
      const size_t bytes = static_cast<size_t>(r.rows[k]) * width * sizeof(T);
      if (int e = writeAll(f.fd, base + r.slot[k] * width, bytes, crc)) fail(e, "append to");
    }
  };
  writeRows(buffer.obsData(), obs);
  writeRows(buffer.actData(), act);
  writeRows(buffer.rewardData(), 1);
  writeRows(buffer.nextObsData(), obs);
  writeRows(buffer.terminatedData(), 1);
  writeRows(buffer.truncatedData(), 1);
  uint32_t ignored = 0;
  const uint32_t segment_crc = crc;
  if (int e = writeAll(f.fd, &segment_crc, sizeof(segment_crc), ignored)) fail(e, "append to");
  // durable before the checkpoint that names it is written
  if (::fdatasync(f.fd) != 0) fail(errno, "fsync");
  const int fd = f.fd;
  f.fd = -1;
  if (::close(fd) != 0) {
    const int e = errno;
    Fd again;
    again.fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (again.fd >= 0 && ::ftruncate(again.fd, static_cast<off_t>(previous.valid_bytes)) != 0) {
    }
    throw std::runtime_error("cannot close the replay log " + path_ + ": " + util::io::ioCause(path_, e));
  }
  ReplayLogState next;
  next.valid_bytes = previous.valid_bytes + sizeof(SegmentHeader) + dataBytes(count, obs, act) + sizeof(uint32_t);
  next.segments = previous.segments + 1;
  next.added = added;
  next.written = high;
  return next;
}

ReplayRestoreReport ReplayLog::restore(ReplayBuffer& buffer, const ReplayLogState& state) const {
  buffer.clear();
  ReplayRestoreReport report;
  if (state.valid_bytes == 0) {
    if (state.added != 0 || state.written != 0 || state.segments != 0) {
      throw std::runtime_error("the checkpoint names an empty replay log but " + std::to_string(state.added) +
                               " transitions: the checkpoint is damaged");
    }
    return report;
  }
  const int obs = buffer.obsDim(), act = buffer.actDim();
  const int64_t cap = buffer.capacity();
  Fd f;
  f.fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (f.fd < 0) {
    throw std::runtime_error("the checkpoint keeps its replay buffer in " + path_ + ", which cannot be opened (" +
                             std::strerror(errno) + "): keep the .replay file beside the .ckpt");
  }
  struct stat st;
  if (::fstat(f.fd, &st) != 0) throw std::runtime_error("cannot stat the replay log " + path_);
  const uint64_t file_size = static_cast<uint64_t>(st.st_size);
  if (file_size < state.valid_bytes) {
    throw std::runtime_error("the replay log " + path_ + " holds " + std::to_string(file_size) +
                             " bytes, fewer than the " + std::to_string(state.valid_bytes) +
                             " its checkpoint names: the log was truncated or replaced");
  }
  auto damaged = [&](uint64_t seg, uint64_t offset, const std::string& what) {
    buffer.clear();
    throw std::runtime_error("the replay log " + path_ + " is damaged at segment " + std::to_string(seg) + " (byte " +
                             std::to_string(offset) + "): " + what +
                             "; resume from an intact copy or start the run again");
  };
  uint64_t offset = 0;
  int64_t end_added = 0;
  for (uint64_t seg = 0; offset < state.valid_bytes; ++seg) {
    SegmentHeader h;
    int err = 0;
    if (offset + sizeof(h) > state.valid_bytes || !readAll(f.fd, &h, sizeof(h), err)) {
      damaged(seg, offset, "a segment header is cut off");
    }
    if (std::memcmp(h.magic, kMagic, 8) != 0) damaged(seg, offset, "not a replay segment");
    if (h.header_crc != headerCrc(h)) damaged(seg, offset, "its header fails its checksum");
    if (h.version != kVersion)
      damaged(seg, offset, "segment version " + std::to_string(h.version) + " is not supported");
    if (h.id != id_) damaged(seg, offset, "the segment belongs to another run's log");
    if (h.obs_dim != obs || h.act_dim != act) {
      damaged(seg, offset,
              "transitions of obs " + std::to_string(h.obs_dim) + ", act " + std::to_string(h.act_dim) +
                  " where the run has obs " + std::to_string(obs) + ", act " + std::to_string(act));
    }
    if (h.count <= 0 || h.count > cap || h.first < 0) damaged(seg, offset, "an impossible transition count");
    const uint64_t seg_bytes = sizeof(h) + dataBytes(h.count, obs, act) + sizeof(uint32_t);
    if (offset + seg_bytes > state.valid_bytes) damaged(seg, offset, "it runs past the bytes the checkpoint names");
    uint32_t crc = util::io::crc32c(0, &h, sizeof(h));
    const Ranges r = ringRanges(h.first, h.count, cap);
    auto readRows = [&](auto* base, int width) {
      using T = std::remove_pointer_t<decltype(base)>;
      for (int k = 0; k < r.n; ++k) {
        const size_t bytes = static_cast<size_t>(r.rows[k]) * width * sizeof(T);
        T* dst = base + r.slot[k] * width;
        if (!readAll(f.fd, dst, bytes, err)) damaged(seg, offset, "its data is cut off");
        crc = util::io::crc32c(crc, dst, bytes);
      }
    };
    readRows(buffer.obsData(), obs);
    readRows(buffer.actData(), act);
    readRows(buffer.rewardData(), 1);
    readRows(buffer.nextObsData(), obs);
    readRows(buffer.terminatedData(), 1);
    readRows(buffer.truncatedData(), 1);
    uint32_t stored = 0;
    if (!readAll(f.fd, &stored, sizeof(stored), err)) damaged(seg, offset, "its checksum is cut off");
    if (stored != crc) damaged(seg, offset, "its data fails its checksum");
    end_added = h.first + h.count;
    offset += seg_bytes;
    ++report.segments;
  }
  if (report.segments != state.segments || end_added != state.written || state.added > state.written) {
    buffer.clear();
    throw std::runtime_error("the replay log " + path_ + " holds " + std::to_string(report.segments) +
                             " segments up to transition " + std::to_string(end_added) +
                             " where its checkpoint names " + std::to_string(state.segments) + " up to " +
                             std::to_string(state.written) + ": the log is not this checkpoint's");
  }
  buffer.restoreCounters(state.added, state.written);
  report.dropped_tail_bytes = file_size - state.valid_bytes;
  return report;
}

}  // namespace cemsac::rl
