// util/thread_team.hpp: every slot runs once per run, shares partition a range.
#include "cemsac/util/thread_team.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cemsac::util {
namespace {

TEST(ThreadTeam, EachSlotRunsOncePerRun) {
  for (int n : {1, 2, 3}) {
    ThreadTeam team(n);
    std::vector<int> hits(n, 0);
    for (int rep = 0; rep < 500; ++rep) {
      auto f = [&](int slot) { ++hits[slot]; };
      team.run(f);
    }
    for (int s = 0; s < n; ++s) EXPECT_EQ(hits[s], 500) << "team " << n << " slot " << s;
  }
}

TEST(ThreadTeam, WorksAfterSleeping) {
  ThreadTeam team(2);
  std::atomic<int> sum{0};
  for (int rep = 0; rep < 3; ++rep) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // workers fall asleep
    auto f = [&](int slot) { sum += slot + 1; };
    team.run(f);
  }
  EXPECT_EQ(sum.load(), 9);
}

TEST(ThreadTeam, SharePartitions) {
  for (int slots : {1, 2, 3, 7}) {
    int64_t prev = 0;
    for (int s = 0; s < slots; ++s) {
      int64_t b, e;
      ThreadTeam::share(100, s, slots, &b, &e);
      EXPECT_EQ(b, prev);
      EXPECT_GE(e, b);
      prev = e;
    }
    EXPECT_EQ(prev, 100);
  }
}

TEST(ThreadTeam, RejectsZeroThreads) { EXPECT_THROW(ThreadTeam(0), std::invalid_argument); }

}  // namespace
}  // namespace cemsac::util
