// The fake env: a known optimal return, terminations, seeds, and its outage hooks.
#include <gtest/gtest.h>

#include "cemsac/env/fake_env.hpp"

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

TEST(FakeEnv, AnOutageShorterThanTheWaitIsWaitedOut) {
  FakeEnv env;
  std::vector<double> obs(3), a(2, 0.0);
  env.failAtStepCall(2, 5.0);
  env.reset(0, 1, obs.data());
  env.step(0, a.data(), obs.data());
  EXPECT_THROW(env.step(0, a.data(), obs.data()), EnvUnavailable);
  EXPECT_THROW(env.reset(0, 1, obs.data()), EnvUnavailable);
  // 5 s of outage: two 2-second waits time out (the env stays down), the third sees it back
  EXPECT_FALSE(env.waitUntilAvailable(2.0));
  EXPECT_THROW(env.reset(0, 1, obs.data()), EnvUnavailable);
  EXPECT_FALSE(env.waitUntilAvailable(2.0));
  EXPECT_THROW(env.reset(0, 1, obs.data()), EnvUnavailable);
  EXPECT_TRUE(env.waitUntilAvailable(2.0));
  EXPECT_NO_THROW(env.reset(0, 1, obs.data()));
  EXPECT_TRUE(env.waitUntilAvailable(0.0));  // up: no wait needed

  // one wait as long as the whole outage sees it back at once
  FakeEnv once;
  once.failAtStepCall(1, 5.0);
  once.reset(0, 1, obs.data());
  EXPECT_THROW(once.step(0, a.data(), obs.data()), EnvUnavailable);
  EXPECT_TRUE(once.waitUntilAvailable(5.0));
  EXPECT_NO_THROW(once.reset(0, 1, obs.data()));
}

TEST(FakeEnv, AnOutageLongerThanTheWaitFails) {
  FakeEnv env;
  std::vector<double> obs(3), a(2, 0.0);
  env.failAtStepCall(1, 90.0);
  env.reset(0, 1, obs.data());
  EXPECT_THROW(env.step(0, a.data(), obs.data()), EnvUnavailable);
  EXPECT_FALSE(env.waitUntilAvailable(60.0));
  EXPECT_THROW(env.reset(0, 1, obs.data()), EnvUnavailable);

  FakeEnv never;
  never.failAtStepCall(1, -1);
  never.reset(0, 1, obs.data());
  EXPECT_THROW(never.step(0, a.data(), obs.data()), EnvUnavailable);
  EXPECT_FALSE(never.waitUntilAvailable(1e9));
  EXPECT_FALSE(never.waitUntilAvailable(1e9));
}

TEST(FakeEnv, ADivergedStepIsTruncatedAndShowsAnUnrelatedState) {
  FakeEnv env, clean;
  env.divergeAtStepCall(3);
  std::vector<double> obs(3), ref(3), a(2, 0.25);
  env.reset(0, 4, obs.data());
  clean.reset(0, 4, ref.data());
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(env.step(0, a.data(), obs.data()).message.empty());
    clean.step(0, a.data(), ref.data());
  }
  EXPECT_TRUE(env.divergedAction().empty());
  const std::vector<double> before = obs;
  const StepOutcome s = env.step(0, a.data(), obs.data());
  const StepOutcome c = clean.step(0, a.data(), ref.data());
  EXPECT_TRUE(s.truncated);
  EXPECT_FALSE(s.terminated);
  EXPECT_EQ(s.reward, 0.0);
  EXPECT_EQ(s.message.rfind("diverged: ", 0), 0u) << s.message;
  EXPECT_TRUE(c.message.empty());
  EXPECT_NE(obs, ref);  // not the state the step would have reached
  EXPECT_EQ(env.divergedObservation(), before);
  EXPECT_EQ(env.divergedAction(), a);
  EXPECT_THROW(env.step(0, a.data(), obs.data()), std::runtime_error);  // the episode ended
}
