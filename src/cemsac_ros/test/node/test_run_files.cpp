// src/node/run_files.hpp: the paths beside a run's bag, and which checkpoint resume:=true picks.
#include "run_files.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace cemsac::node {
namespace {

std::string tempDir() {
  char tmpl[] = "/tmp/cemsac_run_files_XXXXXX";
  const char* d = mkdtemp(tmpl);
  if (!d) throw std::runtime_error("mkdtemp failed");
  return d;
}

void touch(const std::string& path) { std::ofstream(path) << "x"; }

std::string errorOf(const std::string& ckpt, const std::string& bag, const std::string& dir,
                    const std::string& prefix) {
  try {
    findResumeCheckpoint(ckpt, bag, dir, prefix);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RunFiles, PathsBesideTheBag) {
  EXPECT_EQ(checkpointBeside("/runs/a/s0.bag"), "/runs/a/s0.ckpt");
  EXPECT_EQ(checkpointBeside("/runs/a/s0"), "/runs/a/s0.ckpt");
  EXPECT_EQ(replayLogBeside("/runs/a/s0.ckpt"), "/runs/a/s0.replay");
  EXPECT_EQ(replayLogBeside("/runs/a/s0.state"), "/runs/a/s0.state.replay");
}

TEST(RunFiles, DefaultRunDirFollowsRosHome) {
  const char* old = std::getenv("ROS_HOME");
  const std::string saved = old ? old : "";
  setenv("ROS_HOME", "/somewhere/ros", 1);
  EXPECT_EQ(defaultRunDir(), "/somewhere/ros/cemsac");
  if (old) {
    setenv("ROS_HOME", saved.c_str(), 1);
  } else {
    unsetenv("ROS_HOME");
  }
}

TEST(RunFiles, ResumePicksTheNamedThenTheBagsThenTheNewestOfThisRun) {
  const std::string dir = tempDir();
  const std::string older = dir + "/Hopper-v3_sac_s0_20261201.ckpt", newer = dir + "/Hopper-v3_sac_s0_20261202.ckpt";
  const std::string other_seed = dir + "/Hopper-v3_sac_s1_20261203.ckpt", named = dir + "/mine.ckpt";
  for (const auto& f : {older, newer, other_seed, named}) touch(f);
  // modification times decide, not names: make the lexically first one the newest
  struct timespec times[2] = {{0, UTIME_OMIT}, {2000000000, 0}};
  ASSERT_EQ(utimensat(AT_FDCWD, older.c_str(), times, 0), 0);
  EXPECT_EQ(findResumeCheckpoint("", "", dir, "Hopper-v3_sac_s0_"), older);
  EXPECT_EQ(findResumeCheckpoint(named, "", dir, "Hopper-v3_sac_s0_"), named);
  EXPECT_EQ(findResumeCheckpoint("", dir + "/mine.bag", dir, "Hopper-v3_sac_s0_"), named);
  EXPECT_EQ(findResumeCheckpoint("", "", dir, "Hopper-v3_sac_s1_"), other_seed);

  // none of this run, or a named one that is missing: the message says what was looked for
  const std::string none = errorOf("", "", dir, "Ant-v3_sac_s0_");
  EXPECT_NE(none.find("no checkpoint of Ant-v3_sac_s0_* in " + dir), std::string::npos) << none;
  EXPECT_NE(none.find("bag:="), std::string::npos) << none;
  const std::string missing = errorOf("", dir + "/gone.bag", dir, "Hopper-v3_sac_s0_");
  EXPECT_NE(missing.find(dir + "/gone.ckpt does not exist"), std::string::npos) << missing;
  EXPECT_NE(errorOf("", "", dir + "/no_such_dir", "Hopper-v3_sac_s0_").find("no checkpoint"), std::string::npos);
  for (const auto& f : {older, newer, other_seed, named}) std::remove(f.c_str());
  rmdir(dir.c_str());
}

}  // namespace
}  // namespace cemsac::node
