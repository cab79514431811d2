// rl/replay_buffer.hpp: storage and the ring, flags kept apart, uniform sampling with
// replacement from an explicit RNG, memory per task, checkpoints and atomic files.
#include "cemsac/rl/replay_buffer.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

namespace cemsac::rl {
namespace {

// transition i: obs = (i, i + 0.5), act = (-i), reward i, next_obs = (i + 1, i + 1.5)
void addNumbered(ReplayBuffer& buf, int i) {
  const double obs[2] = {double(i), i + 0.5}, next[2] = {i + 1.0, i + 1.5}, act[1] = {-double(i)};
  buf.add(obs, act, i, next, i % 3 == 1, i % 3 == 2);
}

TEST(ReplayBuffer, StoresTransitionsAndFlagsApart) {
  ReplayBuffer buf(2, 1, ReplayConfig{10});
  for (int i = 0; i < 4; ++i) addNumbered(buf, i);
  EXPECT_EQ(buf.size(), 4);
  EXPECT_EQ(buf.position(), 4);
  EXPECT_EQ(buf.obs(2)[1], 2.5f);
  EXPECT_EQ(buf.nextObs(2)[0], 3.0f);
  EXPECT_EQ(buf.act(3)[0], -3.0f);
  EXPECT_EQ(buf.reward(1), 1.0f);
  EXPECT_TRUE(buf.terminated(1));
  EXPECT_FALSE(buf.truncated(1));
  EXPECT_TRUE(buf.truncated(2));
  EXPECT_FALSE(buf.terminated(2));
}

TEST(ReplayBuffer, RingOverwritesTheOldest) {
  ReplayBuffer buf(2, 1, ReplayConfig{3});
  for (int i = 0; i < 5; ++i) addNumbered(buf, i);
  EXPECT_EQ(buf.size(), 3);
  EXPECT_EQ(buf.position(), 2);
  EXPECT_EQ(buf.reward(0), 3.0f);
  EXPECT_EQ(buf.reward(1), 4.0f);
  EXPECT_EQ(buf.reward(2), 2.0f);
}

// rewind() (added for the trainer: an episode the env interrupted is forgotten)
TEST(ReplayBuffer, RewindForgetsTheTransitionsSinceAState) {
  ReplayBuffer buf(2, 1, ReplayConfig{5});
  for (int i = 0; i < 2; ++i) addNumbered(buf, i);
  const int64_t size = buf.size(), pos = buf.position();
  for (int i = 2; i < 4; ++i) addNumbered(buf, i);
  buf.rewind(size, pos);
  EXPECT_EQ(buf.size(), 2);
  EXPECT_EQ(buf.position(), 2);
  addNumbered(buf, 7);
  EXPECT_EQ(buf.reward(2), 7.0f);
  EXPECT_THROW(buf.rewind(4, 4), std::invalid_argument);  // larger than now
  EXPECT_THROW(buf.rewind(1, 3), std::invalid_argument);  // not a state of a filling ring
}

TEST(ReplayBuffer, SamplingIsUniformWithReplacementAndReproducible) {
  ReplayBuffer buf(2, 1, ReplayConfig{100});
  for (int i = 0; i < 10; ++i) addNumbered(buf, i);
  Batch b(256, 2, 1);
  Rng rng(5), ref(5);
  std::vector<int> counts(10, 0);
  for (int rep = 0; rep < 40; ++rep) {
    buf.sample(rng, 256, b);
    ASSERT_EQ(b.size, 256);
    for (int k = 0; k < 256; ++k) {
      const int i = static_cast<int>(ref.uniformInt(10));  // the documented draw
      ASSERT_EQ(b.index[k], i);
      ASSERT_EQ(b.reward[k], float(i));
      ASSERT_EQ(b.obs[2 * k + 1], i + 0.5f);
      ASSERT_EQ(b.next_obs[2 * k], i + 1.0f);
      ASSERT_EQ(b.act[k], -float(i));
      ASSERT_EQ(b.terminated[k], i % 3 == 1 ? 1.0f : 0.0f);
      ASSERT_EQ(b.truncated[k], i % 3 == 2 ? 1.0f : 0.0f);
      ++counts[i];
    }
  }
  // 10240 draws over 10 slots: each count is 1024 +- 4 standard deviations (~30)
  for (int c : counts) EXPECT_NEAR(c, 1024, 125);
}

// The batch's Eigen views show the sampled rows: row k of each view is transition index[k].
TEST(ReplayBuffer, BatchViewsAreTheSampledRows) {
  ReplayBuffer buf(2, 1, ReplayConfig{20});
  for (int i = 0; i < 12; ++i) addNumbered(buf, i);
  Batch b(16, 2, 1);
  Rng rng(8);
  buf.sample(rng, 9, b);
  const BatchView<float> v = b.view();
  ASSERT_EQ(v.obsRows().rows(), 9);
  ASSERT_EQ(v.obsRows().cols(), 2);
  for (int k = 0; k < 9; ++k) {
    const int64_t i = b.index[k];
    EXPECT_EQ(v.obsRows()(k, 0), buf.obs(i)[0]);
    EXPECT_EQ(v.obsRows()(k, 1), buf.obs(i)[1]);
    EXPECT_EQ(v.nextObsRows()(k, 1), buf.nextObs(i)[1]);
    EXPECT_EQ(v.actRows()(k, 0), buf.act(i)[0]);
    EXPECT_EQ(v.rewards()(k), buf.reward(i));
    EXPECT_EQ(v.terminations()(k), buf.terminated(i) ? 1.0f : 0.0f);
    EXPECT_EQ(v.truncations()(k), buf.truncated(i) ? 1.0f : 0.0f);
  }
  // both flags occur among the rows (the check above saw ones and zeros)
  EXPECT_GT(v.terminations().sum() + v.truncations().sum(), 0.0f);
  EXPECT_LT(v.terminations().sum() + v.truncations().sum(), 9.0f);
}

TEST(ReplayBuffer, SampleChecks) {
  ReplayBuffer buf(2, 1, ReplayConfig{5});
  Batch b(4, 2, 1);
  Rng rng(1);
  EXPECT_THROW(buf.sample(rng, 4, b), std::logic_error);
  addNumbered(buf, 0);
  EXPECT_THROW(buf.sample(rng, 5, b), std::invalid_argument);
  Batch wrong(4, 3, 1);
  EXPECT_THROW(buf.sample(rng, 4, wrong), std::invalid_argument);
  EXPECT_THROW(ReplayConfig{0}.validate(), std::invalid_argument);
}

TEST(ReplayBuffer, MemoryPerTask) {
  EXPECT_EQ(ReplayBuffer::bytesPerTransition(11, 3), 106u);     // Hopper
  EXPECT_EQ(ReplayBuffer::bytesPerTransition(17, 6), 166u);     // Walker2d, HalfCheetah
  EXPECT_EQ(ReplayBuffer::bytesPerTransition(111, 8), 926u);    // Ant
  EXPECT_EQ(ReplayBuffer::bytesPerTransition(376, 17), 3082u);  // Humanoid, HumanoidStandup
}

TEST(ReplayBuffer, CheckpointRoundTripAndMismatch) {
  ReplayBuffer a(2, 1, ReplayConfig{4});
  for (int i = 0; i < 6; ++i) addNumbered(a, i);
  std::stringstream s;
  a.save(s);
  ReplayBuffer b(2, 1, ReplayConfig{4});
  b.load(s);
  EXPECT_EQ(b.size(), 4);
  EXPECT_EQ(b.position(), a.position());
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(b.reward(i), a.reward(i));
    EXPECT_EQ(b.obs(i)[1], a.obs(i)[1]);
    EXPECT_EQ(b.terminated(i), a.terminated(i));
    EXPECT_EQ(b.truncated(i), a.truncated(i));
  }
  // the next sample is the same
  Batch ba(3, 2, 1), bb(3, 2, 1);
  Rng r1(9), r2(9);
  a.sample(r1, 3, ba);
  b.sample(r2, 3, bb);
  EXPECT_EQ(ba.obs, bb.obs);
  std::stringstream s2;
  a.save(s2);
  ReplayBuffer c(2, 1, ReplayConfig{5});
  try {
    c.load(s2);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ReplayBuffer: capacity: checkpoint has 4, this object has 5"),
              std::string::npos)
        << e.what();
  }
  std::stringstream s3;
  a.save(s3);
  ReplayBuffer d(3, 1, ReplayConfig{4});
  EXPECT_THROW(d.load(s3), std::runtime_error);
}

TEST(ReplayBuffer, SkipPassesOverASavedBufferWithoutReadingIt) {
  ReplayBuffer a(2, 1, ReplayConfig{8});
  for (int i = 0; i < 5; ++i) addNumbered(a, i);
  std::stringstream s;
  a.save(s);
  s << "after";  // what a checkpoint stores behind the buffer
  ReplayBuffer::skip(s);
  std::string rest;
  s >> rest;
  EXPECT_EQ(rest, "after");
  // a truncated buffer, and a length that does not fit the size, are refused
  std::stringstream full;
  a.save(full);
  const std::string bytes = full.str();
  std::stringstream cut(bytes.substr(0, bytes.size() - 3));
  EXPECT_THROW(ReplayBuffer::skip(cut), std::runtime_error);
  std::string bad = bytes;
  bad[8 + 4 + 4 + 4 + 8] = 7;  // the size field (after magic, version, dims, capacity): 7 slots, arrays of 5
  std::stringstream damaged(bad);
  EXPECT_THROW(ReplayBuffer::skip(damaged), std::runtime_error);
}

TEST(ReplayBuffer, FileCheckpointIsAtomic) {
  const std::string path = ::testing::TempDir() + "cemsac_replay_" + std::to_string(::getpid()) + ".bin";
  ReplayBuffer a(2, 1, ReplayConfig{8});
  for (int i = 0; i < 5; ++i) addNumbered(a, i);
  a.saveFile(path);
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  ReplayBuffer b(2, 1, ReplayConfig{8});
  b.loadFile(path);
  EXPECT_EQ(b.size(), 5);
  EXPECT_EQ(b.nextObs(4)[1], 5.5f);
  std::remove(path.c_str());
  EXPECT_THROW(b.loadFile(path), std::runtime_error);
}

}  // namespace
}  // namespace cemsac::rl
