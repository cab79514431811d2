#include "checkpoint_file.hpp"

#include <cstring>
#include <vector>

#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/checksum.hpp"

namespace cemsac::node {
namespace {

constexpr const char* kMagic = "CSNODE";
constexpr const char* kEndMagic = "CSCKEND";
constexpr uint32_t kVersion = 2;  // 2: whole-file CRC-32C trailer
constexpr size_t kTrailer = 8 + 8 + 4;

void writeString(std::ostream& os, const std::string& s) { io::writeArray(os, s.data(), s.size()); }
std::string readString(std::istream& is, const std::string& what) {
  const auto v = io::readVector<char>(is, 1 << 20, what);
  return std::string(v.begin(), v.end());
}

}  // namespace

void writeCheckpoint(const std::string& path, const CheckpointHeader& h,
                     const std::function<void(std::ostream&)>& body) {
  io::writeFileAtomic(path, [&](std::ostream& os) {
    // everything before the trailer passes through the CRC
    io::CrcStreambuf crc_buf(os.rdbuf());
    std::ostream cos(&crc_buf);
    io::writeHeader(cos, kMagic, kVersion);
    writeString(cos, h.run_id);
    writeString(cos, h.bag_path);
    io::writePod<uint32_t>(cos, h.bag_stamp.sec);
    io::writePod<uint32_t>(cos, h.bag_stamp.nsec);
    body(cos);
    cos.flush();
    io::checkStream(cos, "checkpoint body");
    char end[8] = {0};
    std::memcpy(end, kEndMagic, std::strlen(kEndMagic));
    os.write(end, 8);
    io::writePod<uint64_t>(os, crc_buf.bytes());
    io::writePod<uint32_t>(os, crc_buf.crc());
    io::checkStream(os, "checkpoint trailer");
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
    io::readHeader(is, kMagic, kVersion, "checkpoint " + path);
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
  const uint64_t length = io::readPod<uint64_t>(is, "checkpoint trailer");
  const uint32_t stored = io::readPod<uint32_t>(is, "checkpoint trailer");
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
    crc = io::crc32c(crc, chunk.data(), n);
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
  io::readHeader(is, kMagic, kVersion, "checkpoint " + path);
  r.header.run_id = readString(is, "checkpoint run id");
  r.header.bag_path = readString(is, "checkpoint bag path");
  const uint32_t sec = io::readPod<uint32_t>(is, "checkpoint stamp");
  const uint32_t nsec = io::readPod<uint32_t>(is, "checkpoint stamp");
  r.header.bag_stamp = ros::Time(sec, nsec);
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
