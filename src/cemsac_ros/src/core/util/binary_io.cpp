#include "cemsac/util/binary_io.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace cemsac::util::io {

namespace {
std::string printableMagic(const char* m) {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    const unsigned char c = static_cast<unsigned char>(m[i]);
    if (c == 0) break;
    s += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  return s;
}

// The 8-byte magic field: the name's first 8 characters, '\0'-padded.
void magicField(const char* magic, char out[8]) {
  std::memset(out, 0, 8);
  std::memcpy(out, magic, strnlen(magic, 8));
}

void fsyncPath(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw std::runtime_error("cannot open " + path + " to fsync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error("fsync of " + path + " failed: " + std::strerror(err));
}
}  // namespace

void writeHeader(std::ostream& os, const char* magic, uint32_t version) {
  char m[8];
  magicField(magic, m);
  os.write(m, 8);
  writePod<uint32_t>(os, version);
}

void readHeader(std::istream& is, const char* magic, uint32_t version, const std::string& what) {
  char want[8];
  magicField(magic, want);
  char got[8] = {0};
  is.read(got, 8);
  if (!is) throw std::runtime_error(what + ": unexpected end of checkpoint stream (no header)");
  if (std::memcmp(want, got, 8) != 0) {
    throw std::runtime_error(what + ": not a " + printableMagic(want) + " checkpoint (found magic '" +
                             printableMagic(got) + "')");
  }
  const uint32_t v = readPod<uint32_t>(is, what);
  if (v != version) {
    throw std::runtime_error(what + ": checkpoint format version " + std::to_string(v) +
                             " is not supported (this build reads version " + std::to_string(version) + ")");
  }
}

void checkStream(const std::ios& s, const std::string& what) {
  if (!s) throw std::runtime_error(what + ": stream error");
}

std::string ioCause(const std::string& path, int err) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  struct statvfs st;
  const bool have = ::statvfs(dir.c_str(), &st) == 0;
  const unsigned long long free_bytes = have ? static_cast<unsigned long long>(st.f_bavail) * st.f_frsize : 0;
  if (err == ENOSPC || err == EDQUOT || err == EFBIG || (have && free_bytes == 0)) {
    return "no space left on the device (" + std::to_string(free_bytes) + " bytes free in " + dir +
           "): free some space there or write the run elsewhere";
  }
  return err ? std::string(std::strerror(err)) : std::string("I/O error");
}

void commitTempFile(const std::string& tmp_path, const std::string& path) {
  fsyncPath(tmp_path, false);
  if (std::rename(tmp_path.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + tmp_path + " to " + path + ": " + std::strerror(errno));
  }
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  fsyncPath(dir, true);
}

void failTempFile(const std::string& tmp_path, const std::string& path, const std::string& what, int err) {
  ::unlink(tmp_path.c_str());
  // messages from this function already name the file: do not wrap them twice
  if (what.rfind("cannot write " + path + ":", 0) == 0) throw std::runtime_error(what);
  throw std::runtime_error("cannot write " + path + ": " + ioCause(path, err) + " (" + what +
                           "); the previous file is kept");
}

}  // namespace cemsac::util::io
