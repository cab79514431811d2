// Env slots over one shared model, stepped in parallel: the same results as stepping each slot
// alone, whole-batch validation, the active mask, and exceptions carried back to the caller.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "mujoco_env_server/env_pool.hpp"

using namespace cemsac::env;
using cemsac::deriveSeed;
using cemsac::Rng;

TEST(WorkerPool, RunsEveryItemOnceAndRethrows) {
  WorkerPool pool(3);
  for (int round = 0; round < 50; ++round) {
    std::vector<int> hits(97, 0);
    pool.run(97, [&](int i) { ++hits[i]; });
    for (int h : hits) ASSERT_EQ(h, 1);
  }
  EXPECT_THROW(pool.run(10,
                        [](int i) {
                          if (i == 7) throw std::runtime_error("item 7");
                        }),
               std::runtime_error);
  // the pool still works after an exception
  int sum = 0;
  std::mutex mu;
  pool.run(10, [&](int i) {
    std::lock_guard<std::mutex> l(mu);
    sum += i;
  });
  EXPECT_EQ(sum, 45);
  EXPECT_THROW(WorkerPool(0), std::invalid_argument);
}

TEST(EnvPool, BatchStepEqualsSteppingEachSlotAloneBitForBit) {
  const LoadedTask t = loadTask("Walker2d-v3");
  const int n = 6;
  EnvPool pool(t, n, {}, 21, 3);
  EXPECT_EQ(pool.threads(), 3);
  std::vector<EnvSlot> alone;
  for (int i = 0; i < n; ++i) alone.emplace_back(t, EnvOptions{}, deriveSeed(21, "env_slot", i));
  const int no = pool.slot(0).observationDim(), na = pool.slot(0).actionDim();
  std::vector<double> obs(no), expected(no);
  for (int i = 0; i < n; ++i) {
    pool.slot(i).reset(obs.data());
    alone[i].reset(expected.data());
    ASSERT_EQ(0, std::memcmp(obs.data(), expected.data(), no * sizeof(double)));
  }
  Rng rng(1);
  BatchResult out;
  std::vector<double> actions(n * na);
  for (int step = 0; step < 200; ++step) {
    for (auto& a : actions) a = rng.uniform(-1, 1);
    ASSERT_EQ(pool.checkBatch(actions.data(), actions.size()), "");
    pool.stepBatch(actions.data(), out);
    for (int i = 0; i < n; ++i) {
      const StepResult r = alone[i].step(&actions[i * na], expected.data());
      ASSERT_EQ(0, std::memcmp(&out.observations[i * no], expected.data(), no * sizeof(double))) << step << " " << i;
      ASSERT_EQ(out.rewards[i], r.reward);
      ASSERT_EQ(out.terminated[i], r.terminated);
      ASSERT_EQ(out.truncated[i], r.truncated);
      if (r.end != EpisodeEnd::kNone) {
        pool.slot(i).reset(obs.data());
        alone[i].reset(expected.data());
      }
    }
  }
}

TEST(EnvPool, RejectedBatchStepsNoSlot) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvPool pool(t, 3, {}, 1, 2);
  std::vector<double> obs(11);
  for (int i = 0; i < 3; ++i) pool.slot(i).reset(obs.data());
  std::vector<double> actions(9, 0.1);
  EXPECT_NE(pool.checkBatch(actions.data(), 8).find("num_envs x action_dim = 3 x 3 = 9"), std::string::npos);
  actions[7] = std::numeric_limits<double>::quiet_NaN();
  const std::string why = pool.checkBatch(actions.data(), 9);
  EXPECT_NE(why.find("env slot 2"), std::string::npos) << why;
  EXPECT_NE(why.find("NaN"), std::string::npos) << why;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(pool.slot(i).episodeStep(), 0);
}

TEST(EnvPool, InactiveSlotsAreNeitherCheckedNorStepped) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvPool pool(t, 3, {}, 1, 2);
  std::vector<double> obs(11);
  pool.slot(0).reset(obs.data());
  pool.slot(2).reset(obs.data());  // slot 1 never reset
  std::vector<double> actions(9, 0.1);
  actions[3] = std::numeric_limits<double>::quiet_NaN();  // slot 1's action: ignored
  const uint8_t active[3] = {1, 0, 1};
  EXPECT_NE(pool.checkBatch(actions.data(), 9), "");
  ASSERT_EQ(pool.checkBatch(actions.data(), 9, active), "");
  BatchResult out;
  pool.stepBatch(actions.data(), out, active);
  EXPECT_EQ(pool.slot(0).episodeStep(), 1);
  EXPECT_EQ(pool.slot(1).episodeStep(), 0);
  EXPECT_EQ(pool.slot(2).episodeStep(), 1);
  EXPECT_EQ(out.rewards[1], 0.0);
  EXPECT_EQ(out.episode_steps[1], 0);
}

TEST(EnvPool, DifferentSlotsStartDifferently) {
  const LoadedTask t = loadTask("Ant-v3");
  EnvPool pool(t, 2, {}, 5);
  std::vector<double> a(111), b(111);
  pool.slot(0).reset(a.data());
  pool.slot(1).reset(b.data());
  EXPECT_NE(a, b);
}
