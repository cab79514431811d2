// The viewers' scene: body frames and poses from forward kinematics of a qpos (against MuJoCo's
// own mj_forward on a separate mjData), parent-relative poses that compose back to the world
// poses, the shown geoms and their colours, and that the env's own data is left alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <vector>

#include "mujoco_env_server/env_slot.hpp"
#include "mujoco_env_server/scene.hpp"
#include "mujoco_env_server/task.hpp"

using namespace cemsac::env;

namespace {

// qpos0 moved off its reference in every coordinate (quaternions renormalised by MuJoCo)
std::vector<double> knownQpos(const mjModel* m) {
  std::vector<double> q(m->qpos0, m->qpos0 + m->nq);
  for (int i = 0; i < m->nq; ++i) q[i] += 0.05 * ((i % 5) - 2) + 0.01 * i;
  return q;
}

Pose compose(const Pose& a, const Pose& b) {  // a * b
  Pose out;
  mjtNum p[3];
  mju_rotVecQuat(p, b.pos.data(), a.quat.data());
  for (int k = 0; k < 3; ++k) out.pos[k] = a.pos[k] + p[k];
  mju_mulQuat(out.quat.data(), a.quat.data(), b.quat.data());
  return out;
}

}  // namespace

class SceneTask : public ::testing::TestWithParam<const char*> {};

TEST_P(SceneTask, PosesAreMujocoForwardKinematicsOfQpos) {
  const LoadedTask task = loadTask(GetParam());
  const mjModel* m = task.model.get();
  Scene scene(m);
  ASSERT_EQ(scene.bodies().size(), static_cast<size_t>(m->nbody - 1));
  const std::vector<double> q = knownQpos(m);
  scene.applyQpos(q.data());

  DataPtr ref = makeData(m);
  mju_copy(ref->qpos, q.data(), m->nq);
  mj_forward(m, ref.get());
  for (const BodyFrame& b : scene.bodies()) {
    const Pose w = scene.worldPose(b.id);
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(w.pos[k], ref->xpos[3 * b.id + k]) << b.name;
    for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(w.quat[k], ref->xquat[4 * b.id + k]) << b.name;
    // the parent-relative pose (TF) composes back to the world pose
    const Pose rel = scene.parentPose(b.id);
    const Pose back = b.parent == 0 ? rel : compose(scene.worldPose(b.parent), rel);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back.pos[k], ref->xpos[3 * b.id + k], 1e-12) << b.name;
    double dot = 0;
    for (int k = 0; k < 4; ++k) dot += back.quat[k] * ref->xquat[4 * b.id + k];
    EXPECT_NEAR(std::abs(dot), 1.0, 1e-12) << b.name;
  }
  // a different qpos moves the bodies: the poses are not constants of the model
  std::vector<double> q2 = q;
  for (double& v : q2) v += 0.1;
  scene.applyQpos(q2.data());
  double moved = 0;
  for (const BodyFrame& b : scene.bodies()) {
    for (int k = 0; k < 3; ++k) moved += std::abs(scene.worldPose(b.id).pos[k] - ref->xpos[3 * b.id + k]);
  }
  EXPECT_GT(moved, 1e-3);
}

TEST_P(SceneTask, GeomsAreTheModelsVisibleGeoms) {
  const LoadedTask task = loadTask(GetParam());
  const mjModel* m = task.model.get();
  Scene scene(m);
  EXPECT_TRUE(scene.skipped().empty());
  ASSERT_EQ(scene.geoms().size(), static_cast<size_t>(m->ngeom));  // every geom of these models is shown
  for (const SceneGeom& g : scene.geoms()) {
    EXPECT_EQ(g.body_id, m->geom_bodyid[g.geom_id]);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(g.size[k], m->geom_size[3 * g.geom_id + k]);
    const int t = m->geom_type[g.geom_id];
    const ShapeKind want = t == mjGEOM_PLANE      ? ShapeKind::kPlane
                           : t == mjGEOM_CAPSULE  ? ShapeKind::kCapsule
                           : t == mjGEOM_SPHERE   ? ShapeKind::kSphere
                           : t == mjGEOM_BOX      ? ShapeKind::kBox
                           : t == mjGEOM_CYLINDER ? ShapeKind::kCylinder
                                                  : ShapeKind::kEllipsoid;
    EXPECT_EQ(g.kind, want) << g.name;
  }
}

TEST_P(SceneTask, ViewingLeavesTheEnvsDataAlone) {
  EnvSlot env(loadTask(GetParam()), EnvOptions{}, 7);
  std::vector<double> obs(env.observationDim()), a(env.actionDim(), 0.1);
  env.reset(obs.data());
  env.step(a.data(), obs.data());
  const mjModel* m = env.model();
  const std::vector<double> xpos(env.data()->xpos, env.data()->xpos + 3 * m->nbody);
  Scene scene(m);
  scene.applyQpos(env.data()->qpos, /*for_rendering=*/true);
  EXPECT_EQ(std::vector<double>(env.data()->xpos, env.data()->xpos + 3 * m->nbody), xpos);
  // and the env's xpos is stale by one substep (mj_step computes it before integrating), which is
  // why the viewers recompute from qpos: a recorded qpos must give the pose the live view showed
  double diff = 0;
  for (int i = 0; i < 3 * m->nbody; ++i) diff += std::abs(scene.data()->xpos[i] - xpos[i]);
  EXPECT_GT(diff, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Tasks, SceneTask,
                         ::testing::Values("Hopper-v3", "Ant-v3", "Humanoid-v3", "InvertedPendulum-v2"));

TEST(Scene, ColoursFollowMujocosMaterialRule) {
  const LoadedTask task = loadTask("Hopper-v3");
  const mjModel* m = task.model.get();
  Scene scene(m);
  const int floor = mj_name2id(m, mjOBJ_GEOM, "floor");
  ASSERT_GE(floor, 0);
  for (const SceneGeom& g : scene.geoms()) {
    if (g.geom_id == floor) {
      // default rgba + a checker material (black / 0.8 grey): its mean grey, not white, not 0.5
      EXPECT_NEAR(g.rgba[0], 0.4, 0.02);
      EXPECT_FLOAT_EQ(g.rgba[0], g.rgba[1]);
    } else {
      for (int k = 0; k < 4; ++k) EXPECT_EQ(g.rgba[k], m->geom_rgba[4 * g.geom_id + k]) << g.name;
    }
  }
}

TEST(Scene, HiddenGeomsAndNamesFollowMujocosViewer) {
  const char* xml = R"(<mujoco><worldbody>
      <geom name="ground" type="plane" size="0 0 1" rgba="0 1 0 1"/>
      <body pos="0 0 1"><freejoint/>
        <geom type="box" size="0.1 0.2 0.3"/>
        <geom name="hidden_group" type="sphere" size="0.1" group="3"/>
        <geom name="transparent" type="sphere" size="0.1" rgba="1 0 0 0"/>
        <body name="child" pos="0 0 0.5"><joint type="hinge"/>
          <geom name="egg" type="ellipsoid" size="0.1 0.2 0.3" rgba="1 0 0 1"/></body>
      </body></worldbody></mujoco>)";
  const std::string path = ::testing::TempDir() + "/scene_test.xml";
  std::ofstream(path) << xml;
  ModelPtr model = loadModel(path);
  std::remove(path.c_str());
  Scene scene(model.get());
  ASSERT_EQ(scene.bodies().size(), 2u);
  EXPECT_EQ(scene.bodies()[0].name, "body1");
  EXPECT_EQ(scene.bodies()[1].name, "child");
  EXPECT_EQ(scene.bodies()[1].parent, 1);
  EXPECT_EQ(scene.frameName(0), "world");
  ASSERT_EQ(scene.geoms().size(), 3u);  // ground, the box, the egg
  EXPECT_EQ(scene.geoms()[0].kind, ShapeKind::kPlane);
  EXPECT_EQ(scene.geoms()[1].name, "geom1");
  EXPECT_EQ(scene.geoms()[1].kind, ShapeKind::kBox);
  EXPECT_EQ(scene.geoms()[2].kind, ShapeKind::kEllipsoid);
  EXPECT_EQ(scene.geoms()[2].body_id, 2);
}
