#include "checkpoint_file.hpp"

#include "cemsac/util/binary_io.hpp"

namespace cemsac::node {
namespace {

constexpr const char* kMagic = "CSNODE";
constexpr uint32_t kVersion = 1;

void writeString(std::ostream& os, const std::string& s) { io::writeArray(os, s.data(), s.size()); }
std::string readString(std::istream& is, const std::string& what) {
  const auto v = io::readVector<char>(is, 1 << 20, what);
  return std::string(v.begin(), v.end());
}

}  // namespace

void writeCheckpoint(const std::string& path, const CheckpointHeader& h,
                     const std::function<void(std::ostream&)>& body) {
  io::writeFileAtomic(path, [&](std::ostream& os) {
    io::writeHeader(os, kMagic, kVersion);
    writeString(os, h.run_id);
    writeString(os, h.bag_path);
    io::writePod<uint32_t>(os, h.bag_stamp.sec);
    io::writePod<uint32_t>(os, h.bag_stamp.nsec);
    body(os);
  });
}

CheckpointHeader readCheckpointHeader(std::istream& is, const std::string& path) {
  try {
    io::readHeader(is, kMagic, kVersion, "checkpoint " + path);
    CheckpointHeader h;
    h.run_id = readString(is, "checkpoint run id");
    h.bag_path = readString(is, "checkpoint bag path");
    const uint32_t sec = io::readPod<uint32_t>(is, "checkpoint stamp");
    const uint32_t nsec = io::readPod<uint32_t>(is, "checkpoint stamp");
    h.bag_stamp = ros::Time(sec, nsec);
    return h;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + " is not a cemsac checkpoint (" + e.what() + ")");
  }
}

}  // namespace cemsac::node
