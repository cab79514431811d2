// src/node/checkpoint_file.hpp: the node header's env spec (format 3) round-trips; a file of
// format 2 (before the spec; the six_tasks sweep's runs) is still read, with no spec; other
// versions are refused naming the version.
#include "checkpoint_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/checksum.hpp"

namespace cemsac::node {
namespace {

std::string tempPath(const char* name) {
  return "/tmp/cemsac_ckpt_" + std::to_string(::getpid()) + "_" + name + ".ckpt";
}

// A checkpoint file laid out by hand as format `version` wrote it (magic, version, run id, bag
// path, stamp, [spec flag 0 for version 3], body, trailer): the reader's compatibility is tested
// against the layout, not against the writer of this build.
void writeByHand(const std::string& path, uint32_t version, const std::string& body) {
  std::ostringstream os;
  util::io::writeHeader(os, "CSNODE", version);
  const std::string run = "old_run", bag = "/runs/old.bag";
  util::io::writeArray(os, run.data(), run.size());
  util::io::writeArray(os, bag.data(), bag.size());
  util::io::writePod<uint32_t>(os, 12);
  util::io::writePod<uint32_t>(os, 34);
  if (version >= 3) util::io::writePod<uint8_t>(os, 0);
  os << body;
  const std::string bytes = os.str();
  std::ofstream f(path, std::ios::binary);
  f << bytes;
  char end[8] = {'C', 'S', 'C', 'K', 'E', 'N', 'D', 0};
  f.write(end, 8);
  util::io::writePod<uint64_t>(f, bytes.size());
  util::io::writePod<uint32_t>(f, util::io::crc32c(0, bytes.data(), bytes.size()));
}

std::string rest(CheckpointReader& r) {
  std::string s(r.body_end - static_cast<uint64_t>(r.stream.tellg()), '\0');
  r.stream.read(&s[0], static_cast<std::streamsize>(s.size()));
  return s;
}

TEST(CheckpointFile, TheEnvSpecRoundTrips) {
  const std::string path = tempPath("spec");
  CheckpointHeader h;
  h.run_id = "run";
  h.bag_path = "/runs/run.bag";
  h.bag_stamp = ros::Time(5, 6);
  h.has_spec = true;
  h.spec.env_id = "Humanoid-v3";
  h.spec.obs_dim = 376;
  h.spec.act_dim = 2;
  h.spec.action_low = {-0.4, -0.5};
  h.spec.action_high = {0.4, 0.5};
  h.spec.max_episode_steps = 1000;
  h.spec.dt = 0.015;
  h.spec.num_slots = 5;
  h.spec.contact_forces = "computed";
  writeCheckpoint(path, h, [](std::ostream& os) { os << "BODY"; });
  CheckpointReader r;
  openCheckpoint(path, r);
  EXPECT_EQ(r.header.format_version, 3u);
  ASSERT_TRUE(r.header.has_spec);
  const algo::EnvSpec& s = r.header.spec;
  EXPECT_EQ(s.env_id, "Humanoid-v3");
  EXPECT_EQ(s.obs_dim, 376);
  EXPECT_EQ(s.act_dim, 2);
  EXPECT_EQ(s.action_low, h.spec.action_low);
  EXPECT_EQ(s.action_high, h.spec.action_high);
  EXPECT_EQ(s.max_episode_steps, 1000);
  EXPECT_EQ(s.dt, 0.015);
  EXPECT_EQ(s.contact_forces, "computed");
  EXPECT_EQ(s.num_slots, 1);  // not kept: the slots are the env server's
  EXPECT_EQ(r.header.bag_stamp, ros::Time(5, 6));
  EXPECT_EQ(rest(r), "BODY");
  r.finish();
  // without a spec
  h.has_spec = false;
  writeCheckpoint(path, h, [](std::ostream& os) { os << "BODY"; });
  CheckpointReader r2;
  openCheckpoint(path, r2);
  EXPECT_FALSE(r2.header.has_spec);
  EXPECT_EQ(rest(r2), "BODY");
  std::remove(path.c_str());
}

TEST(CheckpointFile, FormatTwoIsReadWithoutASpec) {
  const std::string path = tempPath("v2");
  writeByHand(path, 2, "TRAINER");
  CheckpointReader r;
  openCheckpoint(path, r);
  EXPECT_EQ(r.header.format_version, 2u);
  EXPECT_FALSE(r.header.has_spec);
  EXPECT_EQ(r.header.run_id, "old_run");
  EXPECT_EQ(r.header.bag_path, "/runs/old.bag");
  EXPECT_EQ(r.header.bag_stamp, ros::Time(12, 34));
  EXPECT_EQ(rest(r), "TRAINER");
  r.finish();
  // the same layout as version 3 (a spec flag of 0) reads the same
  writeByHand(path, 3, "TRAINER");
  CheckpointReader r3;
  openCheckpoint(path, r3);
  EXPECT_EQ(r3.header.format_version, 3u);
  EXPECT_EQ(rest(r3), "TRAINER");
  std::remove(path.c_str());
}

TEST(CheckpointFile, OtherVersionsAreRefusedNamingTheVersion) {
  const std::string path = tempPath("v9");
  for (uint32_t v : {1u, 4u, 9u}) {
    writeByHand(path, v, "TRAINER");
    CheckpointReader r;
    try {
      openCheckpoint(path, r);
      ADD_FAILURE() << "version " << v << " was read";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("checkpoint format version " + std::to_string(v) + " is not supported"),
                std::string::npos)
          << e.what();
    }
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cemsac::node
