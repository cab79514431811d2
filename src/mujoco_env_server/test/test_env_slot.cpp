// The env slot: determinism, state completeness, reset noise, time limit, the subtle parts of
// the benchmark (terminal alive bonus, stale derived quantities, raw control cost), contact
// force modes, divergence handling, input checks and allocation-free steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <vector>

#include "mujoco_env_server/env_slot.hpp"

using namespace cemsac::env;
using cemsac::Rng;

// --- an allocation counter for the no-allocation test ------------------------------------------
// (the replacement operators pair malloc with free; gcc's mismatch warning sees only the names)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
bool g_counting = false;
}  // namespace
void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

std::vector<double> randomAction(const EnvSlot& e, Rng& rng, double scale = 1.0) {
  std::vector<double> a(e.actionDim());
  for (int i = 0; i < e.actionDim(); ++i) a[i] = scale * rng.uniform(e.actionLow()[i], e.actionHigh()[i]);
  return a;
}

// Runs n steps (resetting at episode ends), returning every observation and reward in order.
std::vector<double> rollout(EnvSlot& e, uint64_t action_seed, int n) {
  Rng rng(action_seed);
  std::vector<double> obs(e.observationDim()), trace;
  e.reset(obs.data());
  trace.insert(trace.end(), obs.begin(), obs.end());
  for (int i = 0; i < n; ++i) {
    const auto a = randomAction(e, rng);
    const StepResult r = e.step(a.data(), obs.data());
    trace.insert(trace.end(), obs.begin(), obs.end());
    trace.push_back(r.reward);
    if (r.end != EpisodeEnd::kNone) e.reset(obs.data());
  }
  return trace;
}

::testing::AssertionResult bitEqual(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes " << a.size() << " vs " << b.size();
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0)
      return ::testing::AssertionFailure() << "first difference at " << i << ": " << a[i] << " vs " << b[i];
  return ::testing::AssertionSuccess();
}

class EnvAllTasks : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(EnvAllTasks, SameSeedSameEpisodesBitForBit) {
  const LoadedTask t = loadTask(GetParam());
  EnvSlot a(t, {}, 11), b(t, {}, 11), c(t, {}, 12);
  const auto ta = rollout(a, 5, 300), tb = rollout(b, 5, 300), tc = rollout(c, 5, 300);
  EXPECT_TRUE(bitEqual(ta, tb));
  EXPECT_FALSE(bitEqual(ta, tc)) << "different slot seeds must give different initial states";
}

TEST_P(EnvAllTasks, StateRoundTripReproducesTheNextStepsExactly) {
  const LoadedTask t = loadTask(GetParam());
  EnvSlot e(t, {}, 3);
  Rng rng(8);
  std::vector<double> obs(e.observationDim()), info(e.infoDim());
  e.reset(obs.data());
  for (int i = 0; i < 7; ++i) {
    const auto a = randomAction(e, rng, 0.3);
    e.step(a.data(), obs.data());
  }
  ASSERT_TRUE(e.running());
  const PhysicsState s = e.getState();
  std::vector<std::vector<double>> actions;
  for (int i = 0; i < 5; ++i) actions.push_back(randomAction(e, rng, 0.3));
  auto run = [&](EnvSlot& env) {
    std::vector<double> trace;
    for (const auto& a : actions) {
      const StepResult r = env.step(a.data(), obs.data(), info.data());
      trace.insert(trace.end(), obs.begin(), obs.end());
      trace.insert(trace.end(), info.begin(), info.end());
      trace.push_back(r.reward);
      if (!env.running()) break;
    }
    return trace;
  };
  const auto first = run(e);
  // the same slot, moved on, set back
  e.setState(s, obs.data());
  EXPECT_TRUE(bitEqual(run(e), first));
  // a fresh slot with a different history
  EnvSlot other(t, {}, 99);
  other.reset(obs.data());
  other.setState(s, obs.data());
  EXPECT_TRUE(bitEqual(run(other), first));
}

// The contract of ~get_state/~set_state (cemsac_msgs/srv/GetState.srv): qpos and qvel set back
// reproduce the next step exactly only while the step needs nothing else the previous step left
// behind (the constraint solver's warm start; Ant's and Humanoid's forward-reward reference, a
// body position MuJoCo derived one substep earlier). This measures each task's largest
// difference, relative to max(1, |value|), over random-action episodes, and checks the bounds
// the contract states.
TEST_P(EnvAllTasks, QposQvelRoundTripMatchesTheGetStateContract) {
  const std::string id = GetParam();
  const LoadedTask t = loadTask(id);
  EnvSlot e(t, {}, 5);
  Rng rng(11);
  std::vector<double> obs(e.observationDim()), o1(obs.size()), o2(obs.size());
  double worst = 0;
  int steps = 0, differing = 0;
  for (int episode = 0; episode < 3; ++episode) {
    e.reset(obs.data());
    for (int k = 0; k < 300; ++k) {
      const auto a = randomAction(e, rng);
      const PhysicsState before = e.getState();
      const StepResult r1 = e.step(a.data(), o1.data());
      const PhysicsState after = e.getState();
      // what a client of the services can do: qpos and qvel back, the same action again
      e.setQposQvel(before.qpos.data(), before.qvel.data(), obs.data());
      const StepResult r2 = e.step(a.data(), o2.data());
      ++steps;
      o1.push_back(r1.reward);
      o2.push_back(r2.reward);
      bool same = true;
      for (size_t i = 0; i < o1.size(); ++i) {
        same = same && std::memcmp(&o1[i], &o2[i], sizeof(double)) == 0;
        worst = std::max(worst, std::abs(o1[i] - o2[i]) / std::max(1.0, std::abs(o1[i])));
      }
      o1.pop_back();
      o2.pop_back();
      differing += !same;
      // go on from where the slot really was (the full state is exact, see SetStateReproduces...)
      e.setState(after, obs.data());
      if (r1.end != EpisodeEnd::kNone) break;
    }
  }
  std::printf("%s: qpos/qvel round trip over %d steps: %d differ, largest relative difference %.3g\n", id.c_str(),
              steps, differing, worst);
  if (id == "InvertedPendulum-v2" || id == "InvertedDoublePendulum-v2") {
    EXPECT_EQ(differing, 0) << "no contacts: the contract says exact";
  } else if (id == "Hopper-v3" || id == "Walker2d-v3" || id == "HalfCheetah-v3") {
    EXPECT_LE(worst, 1e-11);
    EXPECT_GT(differing, 0) << "exact now? then GetState.srv can promise more";
  } else {
    // no bound is promised here; this only checks the round trip lands on a nearby step
    EXPECT_LT(worst, 0.5);
    EXPECT_GT(differing, 0) << "exact now? then GetState.srv can promise more";
  }
}

TEST_P(EnvAllTasks, StepsAllocateNothing) {
  const LoadedTask t = loadTask(GetParam());
  EnvSlot e(t, {ContactForces::kComputed}, 1);
  std::vector<double> obs(e.observationDim()), info(e.infoDim()), a(e.actionDim(), 0.0);
  e.reset(obs.data());
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 5 && e.running(); ++i) e.step(a.data(), obs.data(), info.data());
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(AllTasks, EnvAllTasks, ::testing::ValuesIn(taskIds()), [](const auto& info) {
  std::string s = info.param;
  for (auto& c : s)
    if (c == '-') c = '_';
  return s;
});

TEST(EnvSlot, ExplicitSeedGivesTheSameEpisodeOnAnySlot) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvSlot a(t, {}, 1), b(t, {}, 2);
  std::vector<double> oa(11), ob(11);
  a.reseed(77);
  b.reseed(77);
  a.reset(oa.data());
  b.reset(ob.data());
  EXPECT_TRUE(bitEqual(oa, ob));
  // consecutive episodes of one stream differ
  a.reset(oa.data());
  EXPECT_FALSE(bitEqual(oa, ob));
}

TEST(EnvSlot, ResetNoiseUniformWithinBoundsAndRightSpread) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvSlot e(t, {}, 5);
  const mjModel* m = e.model();
  std::vector<double> obs(e.observationDim());
  const int n = 4000;
  double s = 0, s2 = 0;
  for (int k = 0; k < n; ++k) {
    e.reset(obs.data());
    for (int i = 0; i < m->nq; ++i) {
      const double dq = e.data()->qpos[i] - m->qpos0[i];
      ASSERT_GE(dq, -5e-3);
      ASSERT_LT(dq, 5e-3);
      s += dq, s2 += dq * dq;
    }
    for (int i = 0; i < m->nv; ++i) {
      ASSERT_GE(e.data()->qvel[i], -5e-3);
      ASSERT_LT(e.data()->qvel[i], 5e-3);
    }
  }
  const double count = double(n) * m->nq;
  EXPECT_NEAR(s / count, 0.0, 1e-4);
  EXPECT_NEAR(std::sqrt(s2 / count), 5e-3 / std::sqrt(3.0), 5e-5);  // std of U(-a, a) = a / sqrt(3)
}

TEST(EnvSlot, ResetNoiseNormalVelocitiesForHalfCheetah) {
  const LoadedTask t = loadTask("HalfCheetah-v3");
  EnvSlot e(t, {}, 6);
  const mjModel* m = e.model();
  std::vector<double> obs(e.observationDim());
  const int n = 4000;
  double sv = 0, sv2 = 0, sq2 = 0, max_abs_q = 0;
  for (int k = 0; k < n; ++k) {
    e.reset(obs.data());
    for (int i = 0; i < m->nv; ++i) sv += e.data()->qvel[i], sv2 += e.data()->qvel[i] * e.data()->qvel[i];
    for (int i = 0; i < m->nq; ++i) {
      const double dq = e.data()->qpos[i] - m->qpos0[i];
      max_abs_q = std::max(max_abs_q, std::abs(dq));
      sq2 += dq * dq;
    }
  }
  const double count = double(n) * m->nv;
  EXPECT_NEAR(sv / count, 0.0, 3e-3);
  EXPECT_NEAR(std::sqrt(sv2 / count), 0.1, 2e-3);                   // 0.1 * N(0, 1)
  EXPECT_NEAR(std::sqrt(sq2 / count), 0.1 / std::sqrt(3.0), 1e-3);  // U(-0.1, 0.1)
  EXPECT_LE(max_abs_q, 0.1);
}

TEST(EnvSlot, TimeLimitTruncatesAtStep1000AndRefusesTheNext) {
  const LoadedTask t = loadTask("HalfCheetah-v3");
  EnvSlot e(t, {}, 1);
  std::vector<double> obs(e.observationDim()), a(e.actionDim(), 0.0);
  EXPECT_NE(e.checkCanStep().find("never reset"), std::string::npos);
  e.reset(obs.data());
  StepResult r;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(e.checkCanStep(), "");
    r = e.step(a.data(), obs.data());
    if (i < 999) {
      ASSERT_FALSE(r.truncated || r.terminated) << i;
    }
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.episode_step, 1000);
  EXPECT_EQ(e.endReason(), "time_limit");
  EXPECT_NE(e.checkCanStep().find("call reset"), std::string::npos);
}

TEST(EnvSlot, TerminalStepKeepsTheAliveBonusAndReturnsSumRewards) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvSlot e(t, {}, 1);
  std::vector<double> obs(e.observationDim()), info(e.infoDim());
  e.reset(obs.data());
  Rng rng(2);
  double total = 0;
  StepResult r;
  do {
    const auto a = randomAction(e, rng);
    r = e.step(a.data(), obs.data(), info.data());
    total += r.reward;
    EXPECT_DOUBLE_EQ(r.reward, info[0] + info[1] + info[2]);
  } while (r.end == EpisodeEnd::kNone);
  ASSERT_TRUE(r.terminated) << "random actions make the hopper fall within 1000 steps";
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(info[2], 1.0);
  EXPECT_DOUBLE_EQ(e.episodeReturn(), total);
  EXPECT_EQ(e.endReason(), "terminated");
}

TEST(EnvSlot, DerivedQuantitiesAreReadWithoutAnExtraForward) {
  const LoadedTask t = loadTask("Ant-v3");
  EnvSlot e(t, {}, 1);
  std::vector<double> obs(e.observationDim()), info(e.infoDim());
  e.reset(obs.data());
  Rng rng(3);
  const auto a = randomAction(e, rng);
  e.step(a.data(), obs.data(), info.data());
  const mjModel* m = e.model();
  const int torso = mj_name2id(m, mjOBJ_BODY, "torso");
  // info's x_position is the torso xpos as mj_step left it (inside its last RK4 stage) ...
  EXPECT_EQ(info[4], e.data()->xpos[3 * torso]);
  // ... which differs from the position of the final qpos
  DataPtr copy = makeData(m);
  mj_copyData(copy.get(), m, e.data());
  mj_forward(m, copy.get());
  EXPECT_NE(copy->xpos[3 * torso], e.data()->xpos[3 * torso]);
}

TEST(EnvSlot, ControlCostUsesTheRawActionWhilePhysicsSeesItClamped) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvSlot a(t, {}, 1), b(t, {}, 1);
  std::vector<double> oa(11), ob(11), ia(a.infoDim()), ib(b.infoDim());
  a.reset(oa.data());
  b.reset(ob.data());
  const std::vector<double> big = {3.0, -2.0, 1.0}, clamped = {1.0, -1.0, 1.0};
  a.step(big.data(), oa.data(), ia.data());
  b.step(clamped.data(), ob.data(), ib.data());
  EXPECT_TRUE(bitEqual(oa, ob)) << "MuJoCo clamps ctrl for the actuators";
  EXPECT_DOUBLE_EQ(ia[1], -1e-3 * (9 + 4 + 1));
  EXPECT_DOUBLE_EQ(ib[1], -1e-3 * 3);
}

TEST(EnvSlot, ContactForcesStayZeroInBenchmarkModeAndAppearWhenComputed) {
  for (const char* id : {"Ant-v3", "Humanoid-v3"}) {
    const LoadedTask t = loadTask(id);
    EnvSlot bench(t, {ContactForces::kBenchmark}, 1), comp(t, {ContactForces::kComputed}, 1);
    std::vector<double> ob(bench.observationDim()), oc(comp.observationDim());
    const int nb = bench.model()->nbody;
    const int start = bench.observationDim() - 6 * nb;  // cfrc_ext is the last block of both
    bench.reset(ob.data());
    comp.reset(oc.data());
    Rng rng(4);
    double bench_abs = 0, comp_abs = 0;
    for (int i = 0; i < 40 && bench.running() && comp.running(); ++i) {
      const auto a = randomAction(bench, rng);
      bench.step(a.data(), ob.data());
      comp.step(a.data(), oc.data());
      for (int j = start; j < bench.observationDim(); ++j) {
        bench_abs += std::abs(ob[j]);
        comp_abs += std::abs(oc[j]);
      }
    }
    EXPECT_EQ(bench_abs, 0.0) << id;
    EXPECT_GT(comp_abs, 0.0) << id << ": the feet touch the floor within 40 steps";
  }
}

TEST(EnvSlot, DivergingSimulationEndsTheEpisodeAsTruncatedWithAReason) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvSlot e(t, {}, 1);
  std::vector<double> obs(e.observationDim()), a(3, 0.0);
  e.reset(obs.data());
  std::vector<double> qpos(e.data()->qpos, e.data()->qpos + e.nq()), qvel(e.nv(), 0.0);
  qvel[2] = 1e11;  // finite, but beyond what MuJoCo accepts
  e.setQposQvel(qpos.data(), qvel.data(), obs.data());
  const StepResult r = e.step(a.data(), obs.data());
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.end, EpisodeEnd::kDiverged);
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_NE(e.endReason().find("mjWARN_BADQVEL"), std::string::npos) << e.endReason();
  for (double v : obs) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NE(e.checkCanStep(), "");
  e.reset(obs.data());
  EXPECT_EQ(e.checkCanStep(), "");
}

TEST(EnvSlot, ActionChecksNameTheProblem) {
  const LoadedTask t = loadTask("Hopper-v3");
  EnvSlot e(t, {}, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<double> ok = {0.1, 0.2, 0.3}, two = {0.1, 0.2}, with_nan = {0.0, nan, 0.0},
                            with_inf = {inf, 0.0, 0.0}, huge = {0.0, 0.0, 1e11};
  EXPECT_EQ(e.checkAction(ok.data(), 3), "");
  EXPECT_NE(e.checkAction(two.data(), 2).find("2 values but Hopper-v3 takes 3"), std::string::npos);
  EXPECT_NE(e.checkAction(with_nan.data(), 3).find("action[1] is NaN"), std::string::npos);
  EXPECT_NE(e.checkAction(with_inf.data(), 3).find("action[0] is infinite"), std::string::npos);
  EXPECT_NE(e.checkAction(huge.data(), 3).find("1e10"), std::string::npos);
  // numbers in the messages are short: 1e300 is not spelled out in 300 digits
  const std::vector<double> enormous = {0.0, -1e300, 0.0};
  const std::string why = e.checkAction(enormous.data(), 3);
  EXPECT_NE(why.find("action[1] = -1e+300 is beyond"), std::string::npos) << why;
  EXPECT_LT(why.size(), 120u) << why;
  EXPECT_NE(e.checkAction(with_inf.data(), 3).find("(the box is [-1, 1])"), std::string::npos)
      << e.checkAction(with_inf.data(), 3);
}

TEST(EnvSlot, SetQposQvelFollowsGymSetState) {
  const LoadedTask t = loadTask("Walker2d-v3");
  EnvSlot e(t, {}, 1);
  std::vector<double> obs(e.observationDim());
  std::vector<double> qpos(e.nq(), 0.0), qvel(e.nv(), 0.0);
  qpos[1] = 1.1;
  qvel[0] = 0.5;
  e.setQposQvel(qpos.data(), qvel.data(), obs.data());  // a never-reset slot becomes steppable
  EXPECT_EQ(e.checkCanStep(), "");
  EXPECT_EQ(obs[0], 1.1);
  EXPECT_EQ(obs[8], 0.5);
}

TEST(MujocoRuntime, LoadErrorsThrowInsteadOfExiting) {
  EXPECT_THROW(loadModel("/nonexistent.xml"), MujocoError);
  const std::string bad = ::testing::TempDir() + "/bad_model.xml";
  FILE* f = std::fopen(bad.c_str(), "w");
  std::fputs("<mujoco><worldbody><geom type='sphere' size='-1'/></worldbody></mujoco>", f);
  std::fclose(f);
  try {
    loadModel(bad);
    FAIL();
  } catch (const MujocoError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos);
  }
  // mju_error through the installed handler throws rather than waiting for Enter and exiting
  ensureMujocoRuntime();
  EXPECT_THROW(mju_error("provoked"), MujocoError);
}
