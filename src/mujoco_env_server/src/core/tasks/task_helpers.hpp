// What the built-in tasks (one file each in this directory, following shared/spec/tasks.md line
// by line) share: the sums and clips of their rewards, the observation writers, the planar-leg
// base of Hopper and Walker2d, and the pieces of a registration. Internal to mujoco_env_core.
//
// Info values are reward components (costs as negative contributions, as gym reports them),
// then x_position and x_velocity of the task's tracked position.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "mujoco_env_server/task.hpp"

namespace cemsac::env::builtin {

inline double clip(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

inline double sumSquares(const double* x, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += x[i] * x[i];
  return s;
}

inline double sumSquaresClipped(const double* x, int n, double lo, double hi) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double c = clip(x[i], lo, hi);
    s += c * c;
  }
  return s;
}

inline bool allFinite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

// Appends x[0..n) to out, returns the new end.
inline double* put(double* out, const double* x, int n) { return std::copy(x, x + n, out); }
inline double* putClipped(double* out, const double* x, int n, double lo, double hi) {
  for (int i = 0; i < n; ++i) *out++ = clip(x[i], lo, hi);
  return out;
}

// The full Humanoid/HumanoidStandup observation: qpos[2:], qvel, cinert, cvel, qfrc_actuator,
// cfrc_ext (the last four with the world body's rows).
inline void observeHumanoid(const mjModel* m, const mjData* d, double* obs) {
  obs = put(obs, d->qpos + 2, m->nq - 2);
  obs = put(obs, d->qvel, m->nv);
  obs = put(obs, d->cinert, 10 * m->nbody);
  obs = put(obs, d->cvel, 6 * m->nbody);
  obs = put(obs, d->qfrc_actuator, m->nv);
  put(obs, d->cfrc_ext, 6 * m->nbody);
}

// The observation sizes the definitions give for a compiled model (TaskRegistration::observation_size).
inline int planarObservation(const mjModel* m) { return (m->nq - 1) + m->nv; }
inline int humanoidObservation(const mjModel* m) {
  return (m->nq - 2) + m->nv + 10 * m->nbody + 6 * m->nbody + m->nv + 6 * m->nbody;
}

// Hopper-v3 and Walker2d-v3: planar legged robots, x = qpos[0], velocities clipped in the
// observation, alive bonus +1 paid on every step including the terminal one; they differ only in
// their health check.
class PlanarLegTask : public Task {
 public:
  explicit PlanarLegTask(TaskSpec spec)
      : Task(std::move(spec), {"reward_forward", "reward_ctrl", "reward_survive", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    obs = put(obs, d->qpos + 1, m->nq - 1);
    putClipped(obs, d->qvel, m->nv, -10.0, 10.0);
  }

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
                                double* info) const override {
    const double x_after = d->qpos[0];
    const double x_velocity = (x_after - x_before) / dt(m);
    const double forward = 1.0 * x_velocity;
    const double ctrl_cost = 1e-3 * sumSquares(action, m->nu);
    // terminate_when_unhealthy is on, so gym pays the bonus whether or not healthy
    const double survive = 1.0;
    info[0] = forward;
    info[1] = -ctrl_cost;
    info[2] = survive;
    info[3] = x_after;
    info[4] = x_velocity;
    return {forward + survive - ctrl_cost, !healthy(m, d)};
  }

 protected:
  virtual bool healthy(const mjModel* m, const mjData* d) const = 0;
};

// The id of the body or site `name` that `spec`'s task needs; throws MujocoError naming the
// model, the name and the task when the model lacks it.
inline int requireName(const mjModel* m, mjtObj type, const char* name, const TaskSpec& spec) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) {
    throw MujocoError("model " + spec.model_file + " has no " + (type == mjOBJ_BODY ? "body" : "site") + " named '" +
                      name + "', which " + spec.id + " needs");
  }
  return id;
}

// The registration of a task class whose constructor takes the spec only.
template <class T>
TaskRegistration simpleRegistration(TaskSpec spec, int (*observation_size)(const mjModel*)) {
  return {std::move(spec), observation_size,
          [](const TaskSpec& s, const mjModel*) -> std::shared_ptr<const Task> { return std::make_shared<T>(s); }};
}

// The registrations of the built-in tasks, one per file of this directory; builtinTasks()
// (task_registry.cpp) lists them in the order of the spec.
TaskRegistration hopper();
TaskRegistration walker2d();
TaskRegistration halfCheetah();
TaskRegistration ant();
TaskRegistration humanoid();
TaskRegistration humanoidStandup();
TaskRegistration invertedPendulum();
TaskRegistration invertedDoublePendulum();

}  // namespace cemsac::env::builtin
