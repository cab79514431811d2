#include "checkpoint_file.hpp"

#include <cstring>
#include <vector>

#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/checksum.hpp"

namespace cemsac::node {
namespace {

constexpr const char* kMagic = "CSNODE";
constexpr const char* kEndMagic = "CSCKEND";
constexpr uint32_t kVersion = 3;  // 2: whole-file CRC-32C trailer; 3: the env's spec
constexpr uint32_t kOldestVersion = 2;
constexpr size_t kTrailer = 8 + 8 + 4;

void writeString(std::ostream& os, const std::string& s) { util::io::writeArray(os, s.data(), s.size()); }
std::string readString(std::istream& is, const std::string& what) {
  const auto v = util::io::readVector<char>(is, 1 << 20, what);
  return std::string(v.begin(), v.end());
}

// The magic and a version this build reads (kOldestVersion..kVersion); returns the version.
uint32_t readNodeHeader(std::istream& is, const std::string& what) {
  const auto start = is.tellg();
  char magic[8];
  is.read(magic, 8);
  const uint32_t v = util::io::readPod<uint32_t>(is, what);  // throws on a stream too short for a header
  is.seekg(start);
  util::io::readHeader(is, kMagic, v, what);  // checks the magic (the version is v by construction)
  if (v < kOldestVersion || v > kVersion) {
    throw std::runtime_error(what + ": checkpoint format version " + std::to_string(v) +
                             " is not supported (this build reads versions " + std::to_string(kOldestVersion) + " to " +
                             std::to_string(kVersion) + ")");
  }
  return v;
}

void writeSpec(std::ostream& os, const CheckpointHeader& h) {
  util::io::writePod<uint8_t>(os, h.has_spec ? 1 : 0);
  if (!h.has_spec) return;
  const algo::EnvSpec& s = h.spec;
  writeString(os, s.env_id);
  util::io::writePod<int32_t>(os, s.obs_dim);
  util::io::writePod<int32_t>(os, s.act_dim);
  util::io::writeVector(os, s.action_low);
  util::io::writeVector(os, s.action_high);
  util::io::writePod<int32_t>(os, s.max_episode_steps);
  util::io::writePod<double>(os, s.dt);
  writeString(os, s.contact_forces);
}

void readSpec(std::istream& is, CheckpointHeader& h) {
  h.has_spec = util::io::readPod<uint8_t>(is, "checkpoint spec flag") != 0;
  if (!h.has_spec) return;
  algo::EnvSpec& s = h.spec;
  s.env_id = readString(is, "checkpoint spec env id");
  s.obs_dim = util::io::readPod<int32_t>(is, "checkpoint spec obs_dim");
  s.act_dim = util::io::readPod<int32_t>(is, "checkpoint spec act_dim");
  s.action_low = util::io::readVector<double>(is, 1 << 20, "checkpoint spec action_low");
  s.action_high = util::io::readVector<double>(is, 1 << 20, "checkpoint spec action_high");
  s.max_episode_steps = util::io::readPod<int32_t>(is, "checkpoint spec max_episode_steps");
  s.dt = util::io::readPod<double>(is, "checkpoint spec dt");
  s.contact_forces = readString(is, "checkpoint spec contact_forces");
  s.num_slots = 1;
  if (s.obs_dim < 1 || s.act_dim < 1 || s.action_low.size() != static_cast<size_t>(s.act_dim) ||
      s.action_high.size() != static_cast<size_t>(s.act_dim)) {
    throw std::runtime_error("the checkpoint's env spec has inconsistent sizes: the file is damaged");
  }
}

}  // namespace

void writeCheckpoint(const std::string& path, const CheckpointHeader& h,
                     const std::function<void(std::ostream&)>& body) {
  util::io::writeFileAtomic(path, [&](std::ostream& os) {
    // everything before the trailer passes through the CRC
    util::io::CrcStreambuf crc_buf(os.rdbuf());
    std::ostream cos(&crc_buf);
    util::io::writeHeader(cos, kMagic, kVersion);
    writeString(cos, h.run_id);
    writeString(cos, h.bag_path);
    util::io::writePod<uint32_t>(cos, h.bag_stamp.sec);
    util::io::writePod<uint32_t>(cos, h.bag_stamp.nsec);
    writeSpec(cos, h);
    body(cos);
    cos.flush();
    util::io::checkStream(cos, "checkpoint body");
    char end[8] = {0};
    std::memcpy(end, kEndMagic, std::strlen(kEndMagic));
    os.write(end, 8);
    util::io::writePod<uint64_t>(os, crc_buf.bytes());
    util::io::writePod<uint32_t>(os, crc_buf.crc());
    util::io::checkStream(os, "checkpoint trailer");
  });
}

void openCheckpoint(const std::string& path, CheckpointReader& r) {
  r.path = path;
  r.stream = std::ifstream(path, std::ios::binary);
  std::ifstream& is = r.stream;
  if (!is) throw std::runtime_error("cannot open the checkpoint " + path + ": " + std::strerror(errno));
  is.seekg(0, std::ios::end);
  const auto size = static_cast<uint64_t>(is.tellg());
  is.seekg(0);
  // the header first, so that a file of another kind or an older format says so
  try {
    readNodeHeader(is, "checkpoint " + path);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + " is not a checkpoint this version can resume (" + std::string(e.what()) +
                             "): start the run again without resume");
  }
  if (size < kTrailer + 12)
    throw std::runtime_error("the checkpoint " + path + " is truncated (" + std::to_string(size) + " bytes)");
  // the trailer: length and checksum of everything before it
  is.seekg(static_cast<std::streamoff>(size - kTrailer));
  char end[8];
  is.read(end, 8);
  const uint64_t length = util::io::readPod<uint64_t>(is, "checkpoint trailer");
  const uint32_t stored = util::io::readPod<uint32_t>(is, "checkpoint trailer");
  char want[8] = {0};
  std::memcpy(want, kEndMagic, std::strlen(kEndMagic));
  if (std::memcmp(end, want, 8) != 0 || length != size - kTrailer) {
    throw std::runtime_error("the checkpoint " + path + " is truncated or damaged (no valid end marker; " +
                             std::to_string(size) + " bytes): resume from an intact copy or start the run again");
  }
  is.seekg(0);
  std::vector<char> chunk(1 << 20);
  uint32_t crc = 0;
  uint64_t left = length;
  while (left > 0) {
    const size_t n = static_cast<size_t>(std::min<uint64_t>(left, chunk.size()));
    is.read(chunk.data(), static_cast<std::streamsize>(n));
    if (!is) throw std::runtime_error("cannot read the checkpoint " + path + ": " + std::strerror(errno));
    crc = util::io::crc32c(crc, chunk.data(), n);
    left -= n;
  }
  if (crc != stored) {
    char line[160];
    std::snprintf(line, sizeof(line), " fails its checksum (CRC-32C %08x, the file says %08x)", crc, stored);
    throw std::runtime_error("the checkpoint " + path + line +
                             ": it was damaged after it was written; nothing was loaded. Resume from an intact copy or "
                             "start the run again");
  }
  // verified: read the header for real
  is.seekg(0);
  r.header.format_version = readNodeHeader(is, "checkpoint " + path);
  r.header.run_id = readString(is, "checkpoint run id");
  r.header.bag_path = readString(is, "checkpoint bag path");
  const uint32_t sec = util::io::readPod<uint32_t>(is, "checkpoint stamp");
  const uint32_t nsec = util::io::readPod<uint32_t>(is, "checkpoint stamp");
  r.header.bag_stamp = ros::Time(sec, nsec);
  if (r.header.format_version >= 3) readSpec(is, r.header);
  r.body_end = length;
}

void CheckpointReader::finish() {
  const auto pos = stream.tellg();
  if (pos < 0 || static_cast<uint64_t>(pos) != body_end) {
    throw std::runtime_error("the checkpoint " + path + " was not read exactly (" +
                             std::to_string(static_cast<long long>(pos)) + " of " + std::to_string(body_end) +
                             " bytes): it was written by another version");
  }
}

}  // namespace cemsac::node
