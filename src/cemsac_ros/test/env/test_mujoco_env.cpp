// The in-process MuJoCo env (cemsac/env/mujoco_env.hpp): its spec comes from the task, for a
// built-in id and for a task file, which reports its own id (as the env server does).
#include <gtest/gtest.h>

#include <vector>

#include <mujoco_env_server/mujoco_runtime.hpp>

#include "cemsac/env/mujoco_env.hpp"

using cemsac::algo::MujocoEnv;

TEST(MujocoEnv, SpecOfABuiltinTask) {
  MujocoEnv env("Hopper-v3", 2);
  EXPECT_EQ(env.spec().env_id, "Hopper-v3");
  EXPECT_EQ(env.spec().obs_dim, 11);
  EXPECT_EQ(env.spec().act_dim, 3);
  EXPECT_EQ(env.spec().num_slots, 2);
}

TEST(MujocoEnv, ATaskFileReportsItsOwnId) {
  MujocoEnv env(cemsac::env::modelDirectory() + "/examples/wheeled_cart.yaml", 1);
  EXPECT_EQ(env.spec().env_id, "WheeledCart-v0");
  EXPECT_EQ(env.spec().obs_dim, 9);
  EXPECT_EQ(env.spec().act_dim, 2);
  EXPECT_EQ(env.spec().max_episode_steps, 250);
  EXPECT_DOUBLE_EQ(env.spec().dt, 0.02);
  std::vector<double> obs(9), action{1.0, 1.0};
  env.reset(0, 7, obs.data());
  const auto out = env.step(0, action.data(), obs.data());
  EXPECT_GT(out.reward, 0.0);
}
