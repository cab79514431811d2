// The tasks against shared/spec/tasks.md: dimensions and bounds of every task, and rewards,
// terminations and observations on hand-built states.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mujoco_env_server/task.hpp"

using namespace cemsac::env;

namespace {

struct Expected {
  const char* id;
  int nq, nv, nu, obs, frame_skip;
  double timestep, dt;
  int integrator;
  double box;  // symmetric action bound
};

// The table of shared/spec/tasks.md.
const Expected kExpected[] = {
    {"Hopper-v3", 6, 6, 3, 11, 4, 0.002, 0.008, mjINT_RK4, 1.0},
    {"Walker2d-v3", 9, 9, 6, 17, 4, 0.002, 0.008, mjINT_RK4, 1.0},
    {"HalfCheetah-v3", 9, 9, 6, 17, 5, 0.01, 0.05, mjINT_EULER, 1.0},
    {"Ant-v3", 15, 14, 8, 111, 5, 0.01, 0.05, mjINT_RK4, 1.0},
    {"Humanoid-v3", 24, 23, 17, 376, 5, 0.003, 0.015, mjINT_RK4, 0.4},
    {"HumanoidStandup-v2", 24, 23, 17, 376, 5, 0.003, 0.015, mjINT_RK4, 0.4},
    {"InvertedPendulum-v2", 2, 2, 1, 4, 2, 0.02, 0.04, mjINT_RK4, 3.0},
    {"InvertedDoublePendulum-v2", 3, 3, 1, 11, 5, 0.01, 0.05, mjINT_RK4, 1.0},
};

class TaskDims : public ::testing::TestWithParam<Expected> {};

// A task with a data block at a chosen state, derived quantities computed by mj_forward.
struct Bench {
  explicit Bench(const std::string& id)
      : loaded(loadTask(id)), m(loaded.model.get()), data(makeData(m)), d(data.get()) {
    mj_resetData(m, d);
    mj_forward(m, d);
  }
  const Task& task() const { return *loaded.task; }
  RewardAndTermination evaluate(double x_before, const std::vector<double>& action,
                                std::vector<double>* info = nullptr) {
    std::vector<double> scratch(task().infoKeys().size());
    auto& out = info ? *info : scratch;
    out.resize(task().infoKeys().size());
    return task().evaluate(m, d, x_before, action.data(), out.data());
  }
  std::vector<double> observe() const {
    std::vector<double> obs(task().observationDim());
    task().observe(m, d, obs.data());
    return obs;
  }
  // Whether the task ends the episode after a zero action from the reset state with `set`
  // applied to it (set(d) writes the entries under test).
  template <class Set>
  bool terminatedAfter(Set set) {
    mj_resetData(m, d);
    set(d);
    return evaluate(0.0, std::vector<double>(m->nu, 0.0)).terminated;
  }
  double info(const std::vector<double>& values, const std::string& key) const {
    const auto& keys = task().infoKeys();
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return values[i];
    ADD_FAILURE() << "no info key " << key;
    return 0;
  }
  LoadedTask loaded;
  const mjModel* m;
  DataPtr data;
  mjData* d;
};

}  // namespace

TEST_P(TaskDims, MatchTheSpec) {
  const Expected& e = GetParam();
  const LoadedTask t = loadTask(e.id);
  const mjModel* m = t.model.get();
  EXPECT_EQ(m->nq, e.nq);
  EXPECT_EQ(m->nv, e.nv);
  EXPECT_EQ(m->nu, e.nu);
  EXPECT_EQ(t.task->observationDim(), e.obs);
  EXPECT_EQ(t.task->spec().frame_skip, e.frame_skip);
  EXPECT_EQ(t.task->spec().max_episode_steps, 1000);
  EXPECT_DOUBLE_EQ(m->opt.timestep, e.timestep);
  EXPECT_DOUBLE_EQ(m->opt.timestep * e.frame_skip, e.dt);
  EXPECT_EQ(m->opt.integrator, e.integrator);
  for (int i = 0; i < m->nu; ++i) {
    EXPECT_TRUE(m->actuator_ctrllimited[i]) << e.id << " actuator " << i;
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i], -e.box) << e.id << " actuator " << i;
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i + 1], e.box) << e.id << " actuator " << i;
  }
  // the observation buffer is written exactly to its end
  std::vector<double> obs(t.task->observationDim() + 1, -12345.0);
  DataPtr d = makeData(m);
  mj_forward(m, d.get());
  t.task->observe(m, d.get(), obs.data());
  EXPECT_EQ(obs.back(), -12345.0);
  for (int i = 0; i < t.task->observationDim(); ++i) EXPECT_TRUE(std::isfinite(obs[i]));
  // info ends with x_position and x_velocity
  const auto& keys = t.task->infoKeys();
  ASSERT_GE(keys.size(), 3u);
  EXPECT_EQ(keys[keys.size() - 2], "x_position");
  EXPECT_EQ(keys.back(), "x_velocity");
}

INSTANTIATE_TEST_SUITE_P(AllTasks, TaskDims, ::testing::ValuesIn(kExpected), [](const auto& info) {
  std::string s = info.param.id;
  for (auto& c : s)
    if (c == '-') c = '_';
  return s;
});

TEST(TaskHumanoid, HumanoidUsesPgsWith50Iterations) {
  for (const char* id : {"Humanoid-v3", "HumanoidStandup-v2"}) {
    const LoadedTask t = loadTask(id);
    EXPECT_EQ(t.model->opt.solver, mjSOL_PGS) << id;
    EXPECT_EQ(t.model->opt.iterations, 50) << id;
  }
}

TEST(TaskRegistry, UnknownIdListsValidIds) {
  try {
    loadTask("Hopper-v4");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Hopper-v4"), std::string::npos);
    for (const auto& id : taskIds()) EXPECT_NE(msg.find(id), std::string::npos) << id;
  }
  EXPECT_EQ(taskIds().size(), 8u);
}

TEST(TaskRegistry, MissingModelDirectoryIsAClearError) {
  try {
    loadTask("Hopper-v3", "/nonexistent/models");
    FAIL();
  } catch (const MujocoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/models/hopper.xml"), std::string::npos);
  }
}

TEST(TaskContactForces, ParsesBothModesAndRejectsOthers) {
  EXPECT_EQ(parseContactForces("benchmark"), ContactForces::kBenchmark);
  EXPECT_EQ(parseContactForces("computed"), ContactForces::kComputed);
  EXPECT_THROW(parseContactForces("on"), std::invalid_argument);
  EXPECT_EQ(toString(ContactForces::kComputed), "computed");
}

// --- Hopper-v3 -------------------------------------------------------------------------------

TEST(TaskHopper, RewardIsForwardPlusAlivePlusRawControlCost) {
  Bench b("Hopper-v3");
  b.d->qpos[0] = 0.1;
  mj_forward(b.m, b.d);
  std::vector<double> info;
  // (0.1 - 0.092) / 0.008 = 1; the action lies outside the box on purpose: the cost is raw
  const RewardAndTermination o = b.evaluate(0.092, {2.0, -1.0, 0.5}, &info);
  const double ctrl = 1e-3 * (4.0 + 1.0 + 0.25);
  EXPECT_NEAR(b.info(info, "reward_forward"), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_ctrl"), -ctrl);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_survive"), 1.0);
  EXPECT_NEAR(o.reward, 1.0 + 1.0 - ctrl, 1e-12);
  EXPECT_DOUBLE_EQ(b.info(info, "x_position"), 0.1);
  EXPECT_FALSE(o.terminated);
}

TEST(TaskHopper, HealthRangesAreStrict) {
  Bench b("Hopper-v3");
  const double z0 = b.d->qpos[1];
  auto terminatedWith = [&](int qi, double v, bool vel = false) {
    mj_resetData(b.m, b.d);
    (vel ? b.d->qvel : b.d->qpos)[qi] = v;
    return b.evaluate(0.0, {0, 0, 0}).terminated;
  };
  // qpos[1] is rootz: a slide joint with ref 1.25, so z = qpos[1] and the model starts at 1.25
  EXPECT_DOUBLE_EQ(z0, 1.25);
  EXPECT_FALSE(terminatedWith(1, 0.7000001));
  EXPECT_TRUE(terminatedWith(1, 0.7));
  EXPECT_FALSE(terminatedWith(2, 0.1999));
  EXPECT_TRUE(terminatedWith(2, 0.2));
  EXPECT_TRUE(terminatedWith(2, -0.2));
  EXPECT_FALSE(terminatedWith(3, 99.0));
  EXPECT_TRUE(terminatedWith(3, 100.0));        // state_vector()[2:] covers qpos[2:]
  EXPECT_TRUE(terminatedWith(0, 100.0, true));  // ... and all of qvel, qvel[0] included
  EXPECT_FALSE(terminatedWith(0, 1000.0));      // but not qpos[0] (x) ...
  // the alive bonus is paid on the terminal step too
  mj_resetData(b.m, b.d);
  b.d->qpos[1] = 0.5;
  std::vector<double> info;
  const RewardAndTermination o = b.evaluate(b.d->qpos[0], {0, 0, 0}, &info);
  EXPECT_TRUE(o.terminated);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_survive"), 1.0);
  EXPECT_DOUBLE_EQ(o.reward, 1.0);
}

TEST(TaskHopper, ObservationClipsVelocitiesOnly) {
  Bench b("Hopper-v3");
  b.d->qpos[0] = 5.0;  // excluded
  b.d->qpos[3] = 0.3;
  b.d->qvel[0] = 25.0;
  b.d->qvel[4] = -11.0;
  b.d->qvel[5] = 3.0;
  const auto obs = b.observe();
  EXPECT_EQ(obs[0], b.d->qpos[1]);
  EXPECT_EQ(obs[2], 0.3);
  EXPECT_EQ(obs[5], 10.0);
  EXPECT_EQ(obs[9], -10.0);
  EXPECT_EQ(obs[10], 3.0);
}

// --- Walker2d-v3 -----------------------------------------------------------------------------

TEST(TaskWalker2d, HealthRanges) {
  Bench b("Walker2d-v3");
  struct Case {
    double z, angle;
    bool terminated;
  };
  // open intervals: 0.8 < z < 2.0, -1 < angle < 1
  for (const Case& c : {Case{1.25, 0.0, false}, Case{0.8, 0.0, true}, Case{2.0, 0.0, true}, Case{1.99, 0.99, false},
                        Case{1.25, 1.0, true}, Case{1.25, -1.0, true}}) {
    const bool terminated = b.terminatedAfter([&](mjData* d) {
      d->qpos[1] = c.z;
      d->qpos[2] = c.angle;
    });
    EXPECT_EQ(terminated, c.terminated) << "z " << c.z << ", angle " << c.angle;
  }
}

// --- HalfCheetah-v3 --------------------------------------------------------------------------

TEST(TaskHalfCheetah, NoClippingNoTerminationControlCost01) {
  Bench b("HalfCheetah-v3");
  b.d->qvel[2] = 25.0;
  b.d->qpos[0] = 1.0;
  b.d->qpos[1] = -5.0;  // rootz far below the floor: still never terminates
  const auto obs = b.observe();
  EXPECT_EQ(obs[8 + 2], 25.0);
  std::vector<double> info;
  const RewardAndTermination o = b.evaluate(0.5, std::vector<double>(6, 1.0), &info);
  EXPECT_FALSE(o.terminated);
  EXPECT_NEAR(b.info(info, "reward_run"), 0.5 / 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_ctrl"), -0.6);
  EXPECT_NEAR(o.reward, 10.0 - 0.6, 1e-12);
}

// --- Ant-v3 ----------------------------------------------------------------------------------

TEST(TaskAnt, ForwardUsesTorsoXposAndContactCostIsClipped) {
  Bench b("Ant-v3");
  const int torso = mj_name2id(b.m, mjOBJ_BODY, "torso");
  ASSERT_EQ(torso, 1);
  b.d->xpos[3 * torso] = 0.3;  // set the derived quantity directly: the task must read it as is
  b.d->cfrc_ext[6 * 2 + 1] = 3.0;
  b.d->cfrc_ext[6 * 5 + 4] = -0.5;
  std::vector<double> info;
  const RewardAndTermination o = b.evaluate(0.2, std::vector<double>(8, 0.5), &info);
  EXPECT_NEAR(b.info(info, "reward_forward"), 0.1 / 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_ctrl"), -0.5 * 8 * 0.25);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_contact"), -5e-4 * (1.0 + 0.25));
  EXPECT_DOUBLE_EQ(b.info(info, "reward_survive"), 1.0);
  EXPECT_NEAR(o.reward, 2.0 + 1.0 - 1.0 - 5e-4 * 1.25, 1e-12);
  const auto obs = b.observe();
  EXPECT_EQ(obs[13 + 14 + 6 * 2 + 1], 1.0);
  EXPECT_EQ(obs[13 + 14 + 6 * 5 + 4], -0.5);
}

TEST(TaskAnt, HealthIsInclusiveAndNeedsFiniteState) {
  Bench b("Ant-v3");
  auto terminatedWith = [&](double z, double qv0) {
    return b.terminatedAfter([&](mjData* d) {
      d->qpos[2] = z;
      d->qvel[0] = qv0;
    });
  };
  // closed interval 0.2 <= z <= 1.0, and a finite state
  EXPECT_FALSE(terminatedWith(0.2, 0.0));
  EXPECT_FALSE(terminatedWith(1.0, 0.0));
  EXPECT_TRUE(terminatedWith(0.19999, 0.0));
  EXPECT_TRUE(terminatedWith(1.00001, 0.0));
  EXPECT_TRUE(terminatedWith(0.5, std::numeric_limits<double>::quiet_NaN()));
}

// --- Humanoid-v3 -----------------------------------------------------------------------------

TEST(TaskHumanoid, MassCentreForwardCtrlOnDataCtrlAndCappedContactCost) {
  Bench b("Humanoid-v3");
  // the mass centre from xipos, weighted by body mass
  double mass = 0, mx = 0;
  for (int i = 0; i < b.m->nbody; ++i) mass += b.m->body_mass[i], mx += b.m->body_mass[i] * b.d->xipos[3 * i];
  EXPECT_DOUBLE_EQ(b.task().trackedPosition(b.m, b.d), mx / mass);
  for (int i = 0; i < b.m->nu; ++i) b.d->ctrl[i] = 0.4;
  std::vector<double> info;
  const double x = mx / mass;
  // the action argument is ignored: Humanoid penalises data.ctrl
  RewardAndTermination o = b.evaluate(x - 0.015, std::vector<double>(17, 0.0), &info);
  EXPECT_NEAR(b.info(info, "reward_linvel"), 1.25, 1e-9);
  EXPECT_NEAR(b.info(info, "reward_quadctrl"), -0.1 * 17 * 0.16, 1e-12);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_alive"), 5.0);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_impact"), 0.0);
  EXPECT_FALSE(o.terminated);
  b.d->cfrc_ext[6 * 3] = 1e5;  // 5e-7 * 1e10 = 5000 -> capped at 10
  o = b.evaluate(x, std::vector<double>(17, 0.0), &info);
  EXPECT_DOUBLE_EQ(b.info(info, "reward_impact"), -10.0);
  b.d->cfrc_ext[6 * 3] = 1000.0;  // 5e-7 * 1e6 = 0.5
  o = b.evaluate(x, std::vector<double>(17, 0.0), &info);
  EXPECT_NEAR(b.info(info, "reward_impact"), -0.5, 1e-12);
}

TEST(TaskHumanoid, TerminatesOutsideHeightRange) {
  Bench b("Humanoid-v3");
  for (auto [z, term] : {std::pair{1.4, false}, {1.0, true}, {2.0, true}, {1.001, false}}) {
    b.d->qpos[2] = z;
    EXPECT_EQ(b.evaluate(0.0, std::vector<double>(17, 0.0)).terminated, term) << z;
  }
}

TEST(TaskHumanoid, ObservationLayout) {
  Bench b("Humanoid-v3");
  const auto obs = b.observe();
  const int nb = b.m->nbody;
  ASSERT_EQ(nb, 14);
  EXPECT_EQ(obs[0], b.d->qpos[2]);
  EXPECT_EQ(obs[22], b.d->qvel[0]);
  EXPECT_EQ(obs[45], b.d->cinert[0]);
  EXPECT_EQ(obs[45 + 10 * nb], b.d->cvel[0]);
  EXPECT_EQ(obs[45 + 16 * nb], b.d->qfrc_actuator[0]);
  EXPECT_EQ(obs[45 + 16 * nb + 23], b.d->cfrc_ext[0]);
}

// --- HumanoidStandup-v2 ----------------------------------------------------------------------

TEST(TaskHumanoidStandup, HeightOverTimestepNeverTerminates) {
  Bench b("HumanoidStandup-v2");
  b.d->qpos[2] = 0.105;
  for (int i = 0; i < b.m->nu; ++i) b.d->ctrl[i] = 0.1;
  std::vector<double> info;
  const RewardAndTermination o = b.evaluate(0.0, std::vector<double>(17, 0.0), &info);
  EXPECT_NEAR(b.info(info, "reward_linup"), 35.0, 1e-9);  // divided by 0.003, not dt
  EXPECT_NEAR(o.reward, 35.0 - 0.1 * 17 * 0.01 + 1.0, 1e-9);
  EXPECT_FALSE(o.terminated);
  b.d->qpos[2] = -3.0;
  EXPECT_FALSE(b.evaluate(0.0, std::vector<double>(17, 0.0)).terminated);
}

// --- the pendulums ---------------------------------------------------------------------------

TEST(TaskInvertedPendulum, OnePerStepEndsBeyondPoint2) {
  Bench b("InvertedPendulum-v2");
  b.d->qpos[1] = 0.2;
  RewardAndTermination o = b.evaluate(0.0, {0.0});
  EXPECT_EQ(o.reward, 1.0);
  EXPECT_FALSE(o.terminated);
  b.d->qpos[1] = -0.2000001;
  EXPECT_TRUE(b.evaluate(0.0, {0.0}).terminated);
  b.d->qpos[1] = 0.0;
  b.d->qvel[0] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(b.evaluate(0.0, {0.0}).terminated);
}

TEST(TaskInvertedDoublePendulum, RewardFromTipSiteAndVelocities) {
  Bench b("InvertedDoublePendulum-v2");
  b.d->qpos[1] = 0.3;
  b.d->qpos[2] = -0.2;
  b.d->qvel[1] = 2.0;
  b.d->qvel[2] = -3.0;
  b.d->qvel[0] = 20.0;
  mj_forward(b.m, b.d);
  const int tip = mj_name2id(b.m, mjOBJ_SITE, "tip");
  ASSERT_GE(tip, 0);
  const double x = b.d->site_xpos[3 * tip], y = b.d->site_xpos[3 * tip + 2];
  const RewardAndTermination o = b.evaluate(0.0, {0.0});
  const double expected = 10.0 - (0.01 * x * x + (y - 2) * (y - 2)) - (1e-3 * 4.0 + 5e-3 * 9.0);
  EXPECT_NEAR(o.reward, expected, 1e-12);
  EXPECT_EQ(o.terminated, y <= 1.0);
  const auto obs = b.observe();
  EXPECT_EQ(obs[1], std::sin(0.3));
  EXPECT_EQ(obs[3], std::cos(0.3));
  EXPECT_EQ(obs[5], 10.0);  // qvel[0] clipped
  // tip height <= 1 ends the episode
  b.d->qpos[1] = 2.0;
  mj_forward(b.m, b.d);
  EXPECT_LE(b.d->site_xpos[3 * tip + 2], 1.0);
  EXPECT_TRUE(b.evaluate(0.0, {0.0}).terminated);
}
