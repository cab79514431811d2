// CRC-32C (Castagnoli), the checksum of checkpoints and replay-log segments.
//
// Why CRC-32C: it detects every burst error up to 32 bits and any odd number of flipped bits,
// which covers the damage a file actually suffers (a torn write, a flipped sector, an edited
// byte), and x86-64 computes it in hardware (SSE4.2 `crc32`, about 20 GB/s a core) so that
// checking a multi-gigabyte replay log costs far less than reading it. A software table
// (slicing-by-8) serves CPUs without SSE4.2; both give the same value.
#pragma once

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <streambuf>

namespace cemsac::util::io {

// CRC-32C of data, continuing from crc (start with 0): crc32c(crc32c(0, a), b) == crc32c(0, a+b).
uint32_t crc32c(uint32_t crc, const void* data, size_t size);

// An output stream buffer that forwards every byte to another one and keeps the CRC-32C and
// the count of what passed through, so that a checksum can be written after a streamed body
// without holding the body in memory.
class CrcStreambuf : public std::streambuf {
 public:
  explicit CrcStreambuf(std::streambuf* sink) : sink_(sink) {}
  uint32_t crc() const { return crc_; }
  uint64_t bytes() const { return bytes_; }

 protected:
  int_type overflow(int_type ch) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;
  int sync() override { return sink_->pubsync(); }

 private:
  std::streambuf* sink_;
  uint32_t crc_ = 0;
  uint64_t bytes_ = 0;
};

}  // namespace cemsac::util::io
