// The task registry (task.hpp): a task added with registerTask() is served like a built-in one.
// This is the worked example of docs/extending.md, "A task" (and of docs/task_files.md, "Adding
// a built-in task", where the same class is a file of src/core/tasks/): one Task subclass and one
// registration, registered from the test and stepped in an EnvSlot.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "mujoco_env_server/env_slot.hpp"
#include "mujoco_env_server/task.hpp"

using namespace cemsac::env;

namespace {

// A tiny task on the inverted pendulum's model: keep the cart at x = 0.5. Observation: the
// cart's position and velocity; reward: minus the distance; never terminates.
class CartToPointTask : public Task {
 public:
  explicit CartToPointTask(TaskSpec spec) : Task(std::move(spec), {"reward_distance"}) {}
  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }
  void observe(const mjModel*, const mjData* d, double* obs) const override {
    obs[0] = d->qpos[0];
    obs[1] = d->qvel[0];
  }
  RewardAndTermination evaluate(const mjModel*, const mjData* d, double, const double*, double* info) const override {
    info[0] = -std::abs(d->qpos[0] - 0.5);
    return {info[0], false};
  }

  // the registration: the spec (id, model, frame skip, limit, reset noise, observation size),
  // the observation size for a model, and the factory
  static TaskRegistration registration() {
    return {{"CartToPoint-v0", "inverted_pendulum.xml", 2, 50, ResetNoise::kUniform, 0.01, 2},
            [](const mjModel*) { return 2; },
            [](const TaskSpec& s, const mjModel*) -> std::shared_ptr<const Task> {
              return std::make_shared<CartToPointTask>(s);
            }};
  }
};

bool listed(const std::string& id) {
  const auto ids = taskIds();
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

}  // namespace

TEST(TaskRegistry, BuiltinsComeFirstInTheSpecsOrder) {
  const auto ids = taskIds();
  ASSERT_GE(ids.size(), 8u);
  EXPECT_EQ(ids.front(), "Hopper-v3");
  EXPECT_EQ(ids[7], "InvertedDoublePendulum-v2");
}

TEST(TaskRegistry, ARegisteredTaskIsLoadedAndSteppedLikeABuiltinOne) {
  ASSERT_FALSE(listed("CartToPoint-v0"));
  EXPECT_THROW(loadTask("CartToPoint-v0"), std::invalid_argument);
  registerTask(CartToPointTask::registration());
  EXPECT_TRUE(listed("CartToPoint-v0"));
  EXPECT_EQ(taskIds().back(), "CartToPoint-v0");
  EXPECT_EQ(findTaskSpec("CartToPoint-v0").max_episode_steps, 50);

  EnvSlot e(loadTask("CartToPoint-v0"), {}, 0);
  EXPECT_EQ(e.observationDim(), 2);
  EXPECT_EQ(e.infoDim(), 1);
  std::vector<double> obs(2), info(1), a{0.0};
  e.reset(obs.data());
  StepResult r;
  int steps = 0;
  do {
    r = e.step(a.data(), obs.data(), info.data());
    ++steps;
  } while (r.end == EpisodeEnd::kNone);
  EXPECT_EQ(steps, 50);  // its own time limit
  EXPECT_EQ(r.end, EpisodeEnd::kTimeLimit);
  EXPECT_LT(r.reward, 0.0);
  EXPECT_EQ(r.reward, info[0]);

  // one registration per id
  EXPECT_THROW(registerTask(CartToPointTask::registration()), std::invalid_argument);
}

TEST(TaskRegistry, ARegistrationWhoseObservationSizeDoesNotFitTheModelIsRefused) {
  TaskRegistration r = CartToPointTask::registration();
  r.spec.id = "CartToPointWrongSize-v0";
  r.observation_size = [](const mjModel* m) { return m->nq + m->nv; };  // 4, the spec says 2
  registerTask(r);
  EXPECT_THROW(loadTask("CartToPointWrongSize-v0"), MujocoError);
}

TEST(TaskRegistry, IncompleteRegistrationsAreRefused) {
  TaskRegistration r = CartToPointTask::registration();
  r.spec.id = "";
  EXPECT_THROW(registerTask(r), std::invalid_argument);
  r = CartToPointTask::registration();
  r.spec.id = "NoFactory-v0";
  r.make = nullptr;
  EXPECT_THROW(registerTask(r), std::invalid_argument);
  EXPECT_FALSE(listed("NoFactory-v0"));
}
