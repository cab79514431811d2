// rl/replay_log.hpp: a restored buffer equals the live one exactly (wrap-around included), a
// torn or unnamed tail is dropped, damage inside the named bytes is refused, a failed append
// (file size limit: the same path as a full disk) leaves the last named state usable.
#include "cemsac/rl/replay_log.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace cemsac::rl {
namespace {

void addNumbered(ReplayBuffer& buf, int i) {
  const double obs[2] = {double(i), i + 0.5}, next[2] = {i + 1.0, i + 1.5}, act[1] = {-double(i)};
  buf.add(obs, act, i * 0.25, next, i % 3 == 1, i % 5 == 2);
}

// Every slot, every field, and the counters.
void expectSameBuffer(const ReplayBuffer& a, const ReplayBuffer& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.position(), b.position());
  ASSERT_EQ(a.added(), b.added());
  for (int64_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < a.obsDim(); ++k) {
      ASSERT_EQ(a.obs(i)[k], b.obs(i)[k]) << i;
      ASSERT_EQ(a.nextObs(i)[k], b.nextObs(i)[k]) << i;
    }
    ASSERT_EQ(a.act(i)[0], b.act(i)[0]) << i;
    ASSERT_EQ(a.reward(i), b.reward(i)) << i;
    ASSERT_EQ(a.terminated(i), b.terminated(i)) << i;
    ASSERT_EQ(a.truncated(i), b.truncated(i)) << i;
  }
}

uint64_t fileSize(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_size) : 0;
}

class ReplayLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cemsac_replay_log_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    path_ = dir_ + "/run.replay";
  }
  void TearDown() override {
    std::remove(path_.c_str());
    rmdir(dir_.c_str());
  }
  std::string dir_, path_;
};

TEST_F(ReplayLogTest, RestoreEqualsLiveAcrossSegmentsAndWrapAround) {
  ReplayBuffer live(2, 1, ReplayConfig{10});
  ReplayLog log(path_, 42);
  ReplayLogState st;
  int i = 0;
  // segments of 4, 7, 0 (nothing new) and 13 transitions: the ring of 10 wraps twice, the last
  // segment is longer than the ring (only its newest 10 are written)
  for (int n : {4, 7, 0, 13}) {
    for (int k = 0; k < n; ++k) addNumbered(live, i++);
    const ReplayLogState before = st;
    st = log.append(live, st);
    if (n == 0) {
      EXPECT_EQ(st.valid_bytes, before.valid_bytes);
    }
    ReplayBuffer restored(2, 1, ReplayConfig{10});
    const ReplayRestoreReport r = log.restore(restored, st);
    EXPECT_EQ(r.dropped_tail_bytes, 0u);
    expectSameBuffer(live, restored);
  }
  EXPECT_EQ(st.segments, 3u);
  EXPECT_EQ(st.added, 24);
  EXPECT_EQ(st.written, 24);
  EXPECT_EQ(fileSize(path_), st.valid_bytes);
}

TEST_F(ReplayLogTest, RewindBeforeTheCheckpointIsPersistedAsTheLiveBufferHasIt) {
  ReplayBuffer live(2, 1, ReplayConfig{6});
  ReplayLog log(path_, 1);
  ReplayLogState st;
  for (int i = 0; i < 5; ++i) addNumbered(live, i);
  st = log.append(live, st);
  // an interrupted episode: 3 transitions added (wrapping), then forgotten
  const int64_t size = live.size(), pos = live.position();
  for (int i = 100; i < 103; ++i) addNumbered(live, i);
  live.rewind(size, pos);
  EXPECT_EQ(live.added(), 5);
  for (int i = 5; i < 7; ++i) addNumbered(live, i);
  st = log.append(live, st);
  ReplayBuffer restored(2, 1, ReplayConfig{6});
  log.restore(restored, st);
  expectSameBuffer(live, restored);
}

TEST_F(ReplayLogTest, TornOrUnnamedTailIsDroppedAndCutOffByTheNextAppend) {
  ReplayBuffer live(2, 1, ReplayConfig{50});
  ReplayLog log(path_, 7);
  for (int i = 0; i < 10; ++i) addNumbered(live, i);
  const ReplayLogState named = log.append(live, ReplayLogState());
  ReplayBuffer at_checkpoint(2, 1, ReplayConfig{50});
  log.restore(at_checkpoint, named);
  // a whole segment the checkpoint never named (a crash before the checkpoint's rename) ...
  for (int i = 10; i < 15; ++i) addNumbered(live, i);
  log.append(live, named);
  // ... and half of another one (a crash during the append)
  {
    std::ofstream f(path_, std::ios::binary | std::ios::app);
    f.write("CSRSEG\0\0garbage", 15);
  }
  ASSERT_GT(fileSize(path_), named.valid_bytes);
  ReplayBuffer restored(2, 1, ReplayConfig{50});
  const ReplayRestoreReport r = log.restore(restored, named);
  EXPECT_EQ(r.dropped_tail_bytes, fileSize(path_) - named.valid_bytes);
  expectSameBuffer(at_checkpoint, restored);
  // the resumed run adds its own transitions: the tail is cut off first
  addNumbered(restored, 99);
  const ReplayLogState next = log.append(restored, named);
  EXPECT_EQ(fileSize(path_), next.valid_bytes);
  ReplayBuffer again(2, 1, ReplayConfig{50});
  log.restore(again, next);
  expectSameBuffer(restored, again);
}

TEST_F(ReplayLogTest, DamageInsideTheNamedBytesIsRefused) {
  ReplayBuffer live(2, 1, ReplayConfig{50});
  ReplayLog log(path_, 7);
  for (int i = 0; i < 20; ++i) addNumbered(live, i);
  const ReplayLogState st = log.append(live, ReplayLogState());
  {
    std::fstream f(path_, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(100);
    f.put('\x7f');
  }
  ReplayBuffer restored(2, 1, ReplayConfig{50});
  try {
    log.restore(restored, st);
    FAIL() << "a damaged log was restored";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("fails its checksum"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << e.what();
  }
  EXPECT_EQ(restored.size(), 0);
  // a log of another run (other id) and a checkpoint naming more than the file holds
  ReplayLog other(path_, 8);
  EXPECT_THROW(other.restore(restored, st), std::runtime_error);
  ReplayLogState longer = st;
  longer.valid_bytes += 10;
  EXPECT_THROW(log.restore(restored, longer), std::runtime_error);
}

TEST_F(ReplayLogTest, FailedAppendLeavesTheNamedStateUsable) {
  ReplayBuffer live(2, 1, ReplayConfig{5000});
  ReplayLog log(path_, 3);
  for (int i = 0; i < 10; ++i) addNumbered(live, i);
  const ReplayLogState named = log.append(live, ReplayLogState());
  ReplayBuffer at_checkpoint(2, 1, ReplayConfig{5000});
  log.restore(at_checkpoint, named);
  for (int i = 10; i < 4000; ++i) addNumbered(live, i);
  // a file size limit fails the write as a full disk does (EFBIG), without needing root
  struct rlimit old_limit;
  getrlimit(RLIMIT_FSIZE, &old_limit);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = named.valid_bytes + 2000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    log.append(live, named);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(message.find("no space left"), std::string::npos) << message;
  EXPECT_NE(message.find(path_), std::string::npos) << message;
  EXPECT_EQ(fileSize(path_), named.valid_bytes) << "the failed segment was not cut off";
  ReplayBuffer restored(2, 1, ReplayConfig{5000});
  log.restore(restored, named);
  expectSameBuffer(at_checkpoint, restored);
}

}  // namespace
}  // namespace cemsac::rl
