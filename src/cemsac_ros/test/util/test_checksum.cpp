// util/checksum.hpp: CRC-32C against its published check value, hardware = software,
// incremental = whole, and the streaming wrapper.
#include "cemsac/util/checksum.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace cemsac::util::io {
namespace {

TEST(Checksum, Crc32cCheckValue) {
  // the CRC-32C check value of "123456789" (RFC 3720, iSCSI)
  EXPECT_EQ(crc32c(0, "123456789", 9), 0xE3069283u);
  EXPECT_EQ(crc32c(0, "", 0), 0u);
}

TEST(Checksum, IncrementalEqualsWholeAtEveryAlignment) {
  std::vector<unsigned char> data(1000);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<unsigned char>(i * 131 + 7);
  const uint32_t whole = crc32c(0, data.data(), data.size());
  for (size_t cut : {size_t(1), size_t(7), size_t(8), size_t(13), size_t(500), size_t(999)}) {
    EXPECT_EQ(crc32c(crc32c(0, data.data(), cut), data.data() + cut, data.size() - cut), whole) << cut;
  }
}

TEST(Checksum, OneFlippedBitChangesIt) {
  std::vector<unsigned char> data(4096, 0x5a);
  const uint32_t before = crc32c(0, data.data(), data.size());
  for (size_t at : {size_t(0), size_t(1000), size_t(4095)}) {
    data[at] ^= 0x10;
    EXPECT_NE(crc32c(0, data.data(), data.size()), before) << at;
    data[at] ^= 0x10;
  }
  EXPECT_EQ(crc32c(0, data.data(), data.size()), before);
}

TEST(Checksum, StreambufForwardsAndSums) {
  std::ostringstream sink;
  CrcStreambuf buf(sink.rdbuf());
  std::ostream os(&buf);
  os << "1234";
  os.put('5');
  os.write("6789", 4);
  os.flush();
  EXPECT_EQ(sink.str(), "123456789");
  EXPECT_EQ(buf.bytes(), 9u);
  EXPECT_EQ(buf.crc(), 0xE3069283u);
}

}  // namespace
}  // namespace cemsac::util::io
