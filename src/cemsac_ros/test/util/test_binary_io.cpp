// util/binary_io.hpp: headers, arrays, the error messages, atomic files.
#include "cemsac/util/binary_io.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace cemsac::util::io {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(BinaryIo, RoundTrip) {
  std::stringstream s;
  writeHeader(s, "CSTEST", 3);
  writePod<int32_t>(s, -5);
  const std::vector<float> v{1.5f, -2.f, 3.25f};
  writeVector(s, v);
  readHeader(s, "CSTEST", 3, "test");
  EXPECT_EQ(readPod<int32_t>(s, "x"), -5);
  std::vector<float> w(3);
  readArray(s, w.data(), 3, "array");
  EXPECT_EQ(v, w);
}

TEST(BinaryIo, WrongMagicVersionSizeAndTruncationThrowClearly) {
  std::stringstream a;
  writeHeader(a, "CSOTHER", 1);
  EXPECT_NE(
      errorOf([&] { readHeader(a, "CSTEST", 1, "Thing"); }).find("not a CSTEST checkpoint (found magic 'CSOTHER')"),
      std::string::npos);
  std::stringstream b;
  writeHeader(b, "CSTEST", 2);
  EXPECT_NE(errorOf([&] { readHeader(b, "CSTEST", 1, "Thing"); }).find("version 2 is not supported"),
            std::string::npos);
  std::stringstream c;
  const std::vector<double> v(4, 1.0);
  writeVector(c, v);
  std::vector<double> w(5);
  const std::string msg = errorOf([&] { readArray(c, w.data(), 5, "Thing: weights"); });
  EXPECT_NE(msg.find("Thing: weights: size mismatch, checkpoint has 4 elements, this object has 5"), std::string::npos)
      << msg;
  std::stringstream d;
  writePod<uint64_t>(d, 10);  // claims 10 doubles, holds none
  EXPECT_NE(errorOf([&] { readArray(d, w.data(), 10, "Thing"); }).find("unexpected end"), std::string::npos);
  std::stringstream e;
  writePod<int32_t>(e, 3);
  EXPECT_NE(errorOf([&] { readExpect<int32_t>(e, 4, "Thing: obs_dim"); }).find("checkpoint has 3, this object has 4"),
            std::string::npos);
}

TEST(BinaryIo, AtomicFileLeavesNoTemporary) {
  const std::string path = ::testing::TempDir() + "cemsac_io_test_" + std::to_string(::getpid()) + ".bin";
  writeFileAtomic(path, [](std::ostream& os) { writeHeader(os, "CSTEST", 1); });
  std::ifstream is(path, std::ios::binary);
  ASSERT_TRUE(is.good());
  readHeader(is, "CSTEST", 1, "file");
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  std::remove(path.c_str());
}

// A failed write (the writer throws, or the file size limit stops it as a full disk would)
// removes the temporary file, keeps the previous file and names the file and the cause.
TEST(BinaryIo, AtomicFileFailureKeepsThePreviousFileAndNamesTheCause) {
  const std::string path = ::testing::TempDir() + "cemsac_io_fail_" + std::to_string(::getpid()) + ".bin";
  writeFileAtomic(path, [](std::ostream& os) { writeHeader(os, "CSTEST", 1); });
  const std::string msg = errorOf([&] {
    writeFileAtomic(path, [](std::ostream& os) {
      writeHeader(os, "CSTEST", 2);
      throw std::runtime_error("Sac: save: stream error");
    });
  });
  EXPECT_NE(msg.find("cannot write " + path), std::string::npos) << msg;
  EXPECT_NE(msg.find("Sac: save: stream error"), std::string::npos) << msg;
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  {
    std::ifstream is(path, std::ios::binary);
    readHeader(is, "CSTEST", 1, "the previous file");  // still version 1
  }
  struct rlimit old_limit;
  getrlimit(RLIMIT_FSIZE, &old_limit);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string full = errorOf([&] {
    writeFileAtomic(path, [](std::ostream& os) {
      const std::vector<float> big(100000, 1.0f);
      writeHeader(os, "CSTEST", 3);
      writeVector(os, big);
      checkStream(os, "big");
    });
  });
  setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(full.find("no space left on the device"), std::string::npos) << full;
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  std::ifstream is(path, std::ios::binary);
  readHeader(is, "CSTEST", 1, "the previous file");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cemsac::util::io
