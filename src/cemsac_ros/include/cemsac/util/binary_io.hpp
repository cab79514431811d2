// Checkpoint stream helpers: a tiny binary format with a magic/version header per object and a
// length in front of every array, so that a checkpoint of the wrong kind, version, scalar type
// or size fails loudly (std::runtime_error naming what and both sizes) instead of loading
// garbage. Little-endian host format (x86-64); files are not meant to move between
// architectures.
//
// Layout of one object: 8-byte magic, uint32 version, then the object's fields in the order its
// save() writes them. Arrays: uint64 count, then count elements.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cemsac::util::io {

// Writes magic (exactly 8 characters, padded with '\0' if shorter) and version.
void writeHeader(std::ostream& os, const char* magic, uint32_t version);
// Reads and checks a header; throws std::runtime_error("<what>: ...") on a wrong magic or an
// unsupported version, or when the stream ends.
void readHeader(std::istream& is, const char* magic, uint32_t version, const std::string& what);

// Throws std::runtime_error if the stream is in a failed state ("<what>: ...").
void checkStream(const std::ios& s, const std::string& what);

template <class T>
void writePod(std::ostream& os, const T& v) {
  static_assert(std::is_trivially_copyable<T>::value, "writePod needs a trivially copyable type");
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <class T>
T readPod(std::istream& is, const std::string& what) {
  static_assert(std::is_trivially_copyable<T>::value, "readPod needs a trivially copyable type");
  T v{};
  is.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!is) throw std::runtime_error(what + ": unexpected end of checkpoint stream");
  return v;
}

// Reads a value and requires it to equal `expected` ("<what>: file has X, this object has Y").
template <class T>
void readExpect(std::istream& is, const T& expected, const std::string& what) {
  const T v = readPod<T>(is, what);
  if (!(v == expected)) {
    throw std::runtime_error(what + ": checkpoint has " + std::to_string(v) + ", this object has " +
                             std::to_string(expected));
  }
}

template <class T>
void writeArray(std::ostream& os, const T* data, uint64_t count) {
  static_assert(std::is_trivially_copyable<T>::value, "writeArray needs trivially copyable data");
  writePod<uint64_t>(os, count);
  if (count) os.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(count * sizeof(T)));
}

// Reads an array whose count must equal expected_count.
template <class T>
void readArray(std::istream& is, T* data, uint64_t expected_count, const std::string& what) {
  const uint64_t count = readPod<uint64_t>(is, what + " (length)");
  if (count != expected_count) {
    throw std::runtime_error(what + ": size mismatch, checkpoint has " + std::to_string(count) +
                             " elements, this object has " + std::to_string(expected_count));
  }
  if (count) is.read(reinterpret_cast<char*>(data), static_cast<std::streamsize>(count * sizeof(T)));
  if (!is) throw std::runtime_error(what + ": unexpected end of checkpoint stream");
}

template <class T>
void writeVector(std::ostream& os, const std::vector<T>& v) {
  writeArray(os, v.data(), v.size());
}
// Reads a vector of any length (for variable-size fields such as hidden sizes), at most max_count.
template <class T>
std::vector<T> readVector(std::istream& is, uint64_t max_count, const std::string& what) {
  const uint64_t count = readPod<uint64_t>(is, what + " (length)");
  if (count > max_count) {
    throw std::runtime_error(what + ": checkpoint claims " + std::to_string(count) +
                             " elements, more than the allowed " + std::to_string(max_count));
  }
  std::vector<T> v(count);
  if (count) is.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(count * sizeof(T)));
  if (!is) throw std::runtime_error(what + ": unexpected end of checkpoint stream");
  return v;
}

// Writes a file atomically: the writer fills path + ".tmp", which is flushed, fsync'ed and
// renamed over path (and the directory fsync'ed), so a crash leaves either the old or the new
// file, never a torn one. On any failure (the writer's exceptions included) the temporary file
// is removed, the previous file at path is left as it was, and std::runtime_error says which
// file failed and why (for a full device: "no space left on the device", with the free bytes).
template <class Writer>
void writeFileAtomic(const std::string& path, Writer&& writer);

// Why an I/O operation on path failed, for an error message: strerror(err), and for a full
// device (ENOSPC, EDQUOT, EFBIG, or a device with no free bytes left) "no space left on the
// device" with the free bytes of the file's directory.
std::string ioCause(const std::string& path, int err);

// Implementation details of writeFileAtomic (non-template part).
void commitTempFile(const std::string& tmp_path, const std::string& path);
[[noreturn]] void failTempFile(const std::string& tmp_path, const std::string& path, const std::string& what, int err);

}  // namespace cemsac::util::io

#include <cerrno>
#include <fstream>

template <class Writer>
void cemsac::util::io::writeFileAtomic(const std::string& path, Writer&& writer) {
  const std::string tmp = path + ".tmp";
  try {
    {
      std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
      if (!os) failTempFile(tmp, path, "cannot create " + tmp, errno);
      errno = 0;
      writer(os);
      os.flush();
      if (!os) failTempFile(tmp, path, "cannot write " + tmp, errno);
      os.close();
      if (!os) failTempFile(tmp, path, "cannot write " + tmp, errno);
    }
    commitTempFile(tmp, path);
  } catch (const std::exception& e) {
    // the writer's own error (a stream error deep in a save()) is caught here too: name the
    // file and the device's state, and leave no temporary file behind
    failTempFile(tmp, path, e.what(), errno);
  }
}
