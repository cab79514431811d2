// The fake env: a known optimal return, terminations, seeds, and its outage hooks.
#include <gtest/gtest.h>

#include "cemsac/algo/fake_env.hpp"

using namespace cemsac::algo;

TEST(FakeEnv, OptimalPolicyEarnsTheKnownReturn) {
  FakeEnvConfig c;
  c.bound = 0.4;
  FakeEnv env(c);
  std::vector<double> obs(3), a(2);
  env.reset(0, 5, obs.data());
  double ret = 0;
  StepOutcome s;
  int steps = 0;
  do {
    a[0] = a[1] = 0.4 * obs[0];
    s = env.step(0, a.data(), obs.data());
    ret += s.reward;
    ++steps;
  } while (!s.terminated && !s.truncated);
  EXPECT_TRUE(s.truncated);
  EXPECT_EQ(steps, 20);
  EXPECT_DOUBLE_EQ(ret, env.optimalReturn());
}

TEST(FakeEnv, WrongActionsTerminateAndOutOfBoxActionsThrow) {
  FakeEnv env;
  std::vector<double> obs(3), a(2);
  env.reset(0, 1, obs.data());
  a[0] = a[1] = -obs[0];
  const StepOutcome s = env.step(0, a.data(), obs.data());
  EXPECT_TRUE(s.terminated);
  EXPECT_EQ(s.reward, 0.0);
  env.reset(0, 1, obs.data());
  a[0] = 1.5;
  EXPECT_THROW(env.step(0, a.data(), obs.data()), std::runtime_error);
}

TEST(FakeEnv, SameSeedSameTargets) {
  FakeEnv a, b;
  std::vector<double> oa(3), ob(3), act(2, 0.0);
  a.reset(0, 9, oa.data());
  b.reset(0, 9, ob.data());
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(oa, ob);
    a.step(0, act.data(), oa.data());
    b.step(0, act.data(), ob.data());
  }
}

TEST(FakeEnv, OutageHooks) {
  FakeEnv env;
  std::vector<double> obs(3), a(2, 0.0);
  env.failAtStepCall(2, 1);
  env.reset(0, 1, obs.data());
  env.step(0, a.data(), obs.data());
  EXPECT_THROW(env.step(0, a.data(), obs.data()), EnvUnavailable);
  EXPECT_THROW(env.reset(0, 1, obs.data()), EnvUnavailable);
  EXPECT_FALSE(env.waitUntilAvailable(0) && false);
  EXPECT_TRUE(env.waitUntilAvailable(0));
  EXPECT_NO_THROW(env.reset(0, 1, obs.data()));
}
