// src/node/run_files.hpp: the paths beside a run's bag, and which checkpoint resume:=true picks.
#include "run_files.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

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

TEST(RunFiles, KeptCheckpointsAreLinksThatSurviveTheNextCheckpointAndAreNotResumed) {
  const std::string dir = tempDir();
  const std::string ckpt = dir + "/run.ckpt";
  EXPECT_EQ(keptCheckpointDir(ckpt), dir + "/run.policies");
  EXPECT_EQ(keptCheckpointPath(ckpt, 95434), dir + "/run.policies/steps_0095434.ckpt");
  EXPECT_TRUE(isKeptCheckpoint(keptCheckpointPath(ckpt, 5)));
  EXPECT_FALSE(isKeptCheckpoint(ckpt));
  EXPECT_TRUE(existingRunFiles(dir + "/run.bag", false, ckpt).empty());

  std::ofstream(ckpt) << "generation 1";
  keepCheckpoint(ckpt, 5000);
  // the trainer replaces its checkpoint by rename (util::io::writeFileAtomic): the kept one stays
  std::ofstream(dir + "/run.ckpt.tmp") << "generation 2";
  ASSERT_EQ(std::rename((dir + "/run.ckpt.tmp").c_str(), ckpt.c_str()), 0);
  keepCheckpoint(ckpt, 10000);
  keepCheckpoint(ckpt, 10000);  // again (a resumed run at the same point): replaced, not refused
  const std::vector<std::string> kept = keptCheckpoints(ckpt);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], keptCheckpointPath(ckpt, 5000));
  std::string text;
  std::getline(std::ifstream(kept[0]), text);
  EXPECT_EQ(text, "generation 1");
  std::getline(std::ifstream(kept[1]), text);
  EXPECT_EQ(text, "generation 2");

  // an earlier run's kept checkpoints are its files; resuming one is refused with the reason
  const std::vector<std::string> earlier = existingRunFiles(dir + "/run.bag", false, ckpt);
  ASSERT_EQ(earlier.size(), 2u);
  EXPECT_EQ(earlier[1], dir + "/run.policies (2 kept checkpoints)");
  const std::string refused = errorOf(kept[0], "", dir, "x");
  EXPECT_NE(refused.find("is a kept checkpoint: its run went on past it"), std::string::npos) << refused;

  // a folder that cannot be created: the cause is named
  std::ofstream(dir + "/blocked.policies") << "a file, not a folder";
  std::ofstream(dir + "/blocked.ckpt") << "x";
  try {
    keepCheckpoint(dir + "/blocked.ckpt", 1);
    ADD_FAILURE() << "kept into a file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("blocked.policies"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cemsac::node
