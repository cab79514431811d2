// The eight Gym MuJoCo tasks, one class each, following shared/spec/tasks.md line by line, and
// the task registry (builtinTasks(): one registration per task).
// Info values are reward components (costs as negative contributions, as gym reports them),
// then x_position and x_velocity of the task's tracked position.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "mujoco_env_server/task.hpp"
#include "mujoco_env_server/task_file.hpp"

namespace cemsac::env {
namespace {

double clip(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

double sumSquares(const double* x, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += x[i] * x[i];
  return s;
}

double sumSquaresClipped(const double* x, int n, double lo, double hi) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double c = clip(x[i], lo, hi);
    s += c * c;
  }
  return s;
}

bool allFinite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

// Appends x[0..n) to out, returns the new end.
double* put(double* out, const double* x, int n) { return std::copy(x, x + n, out); }
double* putClipped(double* out, const double* x, int n, double lo, double hi) {
  for (int i = 0; i < n; ++i) *out++ = clip(x[i], lo, hi);
  return out;
}

// The full Humanoid/HumanoidStandup observation: qpos[2:], qvel, cinert, cvel, qfrc_actuator,
// cfrc_ext (the last four with the world body's rows).
void observeHumanoid(const mjModel* m, const mjData* d, double* obs) {
  obs = put(obs, d->qpos + 2, m->nq - 2);
  obs = put(obs, d->qvel, m->nv);
  obs = put(obs, d->cinert, 10 * m->nbody);
  obs = put(obs, d->cvel, 6 * m->nbody);
  obs = put(obs, d->qfrc_actuator, m->nv);
  put(obs, d->cfrc_ext, 6 * m->nbody);
}

// ---------------------------------------------------------------------------------------------
// Hopper-v3 and Walker2d-v3: planar legged robots, x = qpos[0], velocities clipped in the
// observation, alive bonus +1 paid on every step including the terminal one.
class PlanarLegTask : public Task {
 public:
  explicit PlanarLegTask(TaskSpec spec)
      : Task(std::move(spec), {"reward_forward", "reward_ctrl", "reward_survive", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    obs = put(obs, d->qpos + 1, m->nq - 1);
    putClipped(obs, d->qvel, m->nv, -10.0, 10.0);
  }

  StepOutcome evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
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

class HopperTask : public PlanarLegTask {
 public:
  using PlanarLegTask::PlanarLegTask;

 protected:
  bool healthy(const mjModel* m, const mjData* d) const override {
    // state_vector()[2:] = qpos[2:] and all of qvel, each strictly inside (-100, 100)
    for (int i = 2; i < m->nq; ++i)
      if (!(-100.0 < d->qpos[i] && d->qpos[i] < 100.0)) return false;
    for (int i = 0; i < m->nv; ++i)
      if (!(-100.0 < d->qvel[i] && d->qvel[i] < 100.0)) return false;
    const double z = d->qpos[1], angle = d->qpos[2];
    return 0.7 < z && -0.2 < angle && angle < 0.2;
  }
};

class Walker2dTask : public PlanarLegTask {
 public:
  using PlanarLegTask::PlanarLegTask;

 protected:
  bool healthy(const mjModel*, const mjData* d) const override {
    const double z = d->qpos[1], angle = d->qpos[2];
    return 0.8 < z && z < 2.0 && -1.0 < angle && angle < 1.0;
  }
};

// ---------------------------------------------------------------------------------------------
// HalfCheetah-v3: never terminates, no velocity clipping, control cost 0.1.
class HalfCheetahTask : public Task {
 public:
  explicit HalfCheetahTask(TaskSpec spec)
      : Task(std::move(spec), {"reward_run", "reward_ctrl", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    obs = put(obs, d->qpos + 1, m->nq - 1);
    put(obs, d->qvel, m->nv);
  }

  StepOutcome evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
                       double* info) const override {
    const double x_after = d->qpos[0];
    const double x_velocity = (x_after - x_before) / dt(m);
    const double forward = 1.0 * x_velocity;
    const double ctrl_cost = 0.1 * sumSquares(action, m->nu);
    info[0] = forward;
    info[1] = -ctrl_cost;
    info[2] = x_after;
    info[3] = x_velocity;
    return {forward - ctrl_cost, false};
  }
};

// ---------------------------------------------------------------------------------------------
// Ant-v3: forward progress of the torso body's xpos; contact forces clipped to [-1, 1] in the
// observation and the contact cost (zero in benchmark mode, where cfrc_ext is never computed).
class AntTask : public Task {
 public:
  AntTask(TaskSpec spec, int torso)
      : Task(std::move(spec),
             {"reward_forward", "reward_ctrl", "reward_contact", "reward_survive", "x_position", "x_velocity"}),
        torso_(torso) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->xpos[3 * torso_]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    obs = put(obs, d->qpos + 2, m->nq - 2);
    obs = put(obs, d->qvel, m->nv);
    putClipped(obs, d->cfrc_ext, 6 * m->nbody, -1.0, 1.0);
  }

  StepOutcome evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
                       double* info) const override {
    const double x_after = d->xpos[3 * torso_];
    const double x_velocity = (x_after - x_before) / dt(m);
    const double forward = x_velocity;
    const double ctrl_cost = 0.5 * sumSquares(action, m->nu);
    const double contact_cost = 5e-4 * sumSquaresClipped(d->cfrc_ext, 6 * m->nbody, -1.0, 1.0);
    const double survive = 1.0;
    const double z = d->qpos[2];
    const bool healthy = allFinite(d->qpos, m->nq) && allFinite(d->qvel, m->nv) && 0.2 <= z && z <= 1.0;
    info[0] = forward;
    info[1] = -ctrl_cost;
    info[2] = -contact_cost;
    info[3] = survive;
    info[4] = x_after;
    info[5] = x_velocity;
    return {forward + survive - ctrl_cost - contact_cost, !healthy};
  }

 private:
  int torso_;
};

// ---------------------------------------------------------------------------------------------
// Humanoid-v3: forward progress of the mass centre (xipos weighted by body mass), weight 1.25;
// control cost on data.ctrl (the raw action as set); contact cost capped at 10.
class HumanoidTask : public Task {
 public:
  explicit HumanoidTask(TaskSpec spec)
      : Task(std::move(spec),
             {"reward_linvel", "reward_quadctrl", "reward_alive", "reward_impact", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel* m, const mjData* d) const override {
    double mass = 0.0, moment = 0.0;
    for (int b = 0; b < m->nbody; ++b) {
      mass += m->body_mass[b];
      moment += m->body_mass[b] * d->xipos[3 * b];
    }
    return moment / mass;
  }

  void observe(const mjModel* m, const mjData* d, double* obs) const override { observeHumanoid(m, d, obs); }

  StepOutcome evaluate(const mjModel* m, const mjData* d, double x_before, const double*, double* info) const override {
    const double x_after = trackedPosition(m, d);
    const double x_velocity = (x_after - x_before) / dt(m);
    const double forward = 1.25 * x_velocity;
    const double ctrl_cost = 0.1 * sumSquares(d->ctrl, m->nu);
    const double contact_cost = std::min(5e-7 * sumSquares(d->cfrc_ext, 6 * m->nbody), 10.0);
    const double alive = 5.0;
    const double z = d->qpos[2];
    info[0] = forward;
    info[1] = -ctrl_cost;
    info[2] = alive;
    info[3] = -contact_cost;
    info[4] = x_after;
    info[5] = x_velocity;
    return {forward + alive - ctrl_cost - contact_cost, !(1.0 < z && z < 2.0)};
  }
};

// ---------------------------------------------------------------------------------------------
// HumanoidStandup-v2: reward for height qpos[2] divided by the physics timestep (not dt), never
// terminates; x_position/x_velocity report qpos[0] for diagnostics only.
class HumanoidStandupTask : public Task {
 public:
  explicit HumanoidStandupTask(TaskSpec spec)
      : Task(std::move(spec),
             {"reward_linup", "reward_quadctrl", "reward_impact", "reward_alive", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override { observeHumanoid(m, d, obs); }

  StepOutcome evaluate(const mjModel* m, const mjData* d, double x_before, const double*, double* info) const override {
    const double uph = (d->qpos[2] - 0.0) / m->opt.timestep;
    const double ctrl_cost = 0.1 * sumSquares(d->ctrl, m->nu);
    const double impact_cost = std::min(0.5e-6 * sumSquares(d->cfrc_ext, 6 * m->nbody), 10.0);
    info[0] = uph;
    info[1] = -ctrl_cost;
    info[2] = -impact_cost;
    info[3] = 1.0;
    info[4] = d->qpos[0];
    info[5] = (d->qpos[0] - x_before) / dt(m);
    return {uph - ctrl_cost - impact_cost + 1.0, false};
  }
};

// ---------------------------------------------------------------------------------------------
// InvertedPendulum-v2: +1 per step; ends when the pole leaves |angle| <= 0.2 or the state is
// not finite.
class InvertedPendulumTask : public Task {
 public:
  explicit InvertedPendulumTask(TaskSpec spec)
      : Task(std::move(spec), {"reward_survive", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    obs = put(obs, d->qpos, m->nq);
    put(obs, d->qvel, m->nv);
  }

  StepOutcome evaluate(const mjModel* m, const mjData* d, double x_before, const double*, double* info) const override {
    const bool ok = allFinite(d->qpos, m->nq) && allFinite(d->qvel, m->nv) && std::abs(d->qpos[1]) <= 0.2;
    info[0] = 1.0;
    info[1] = d->qpos[0];
    info[2] = (d->qpos[0] - x_before) / dt(m);
    return {1.0, !ok};
  }
};

// ---------------------------------------------------------------------------------------------
// InvertedDoublePendulum-v2: alive bonus 10 minus the tip's distance from (0, 2) and joint
// velocity penalties; ends when the tip's height drops to 1 or below.
class InvertedDoublePendulumTask : public Task {
 public:
  InvertedDoublePendulumTask(TaskSpec spec, int tip)
      : Task(std::move(spec), {"reward_alive", "reward_distance", "reward_velocity", "x_position", "x_velocity"}),
        tip_(tip) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    *obs++ = d->qpos[0];
    for (int i = 1; i < m->nq; ++i) *obs++ = std::sin(d->qpos[i]);
    for (int i = 1; i < m->nq; ++i) *obs++ = std::cos(d->qpos[i]);
    obs = putClipped(obs, d->qvel, m->nv, -10.0, 10.0);
    putClipped(obs, d->qfrc_constraint, m->nv, -10.0, 10.0);
  }

  StepOutcome evaluate(const mjModel* m, const mjData* d, double x_before, const double*, double* info) const override {
    const double x = d->site_xpos[3 * tip_], y = d->site_xpos[3 * tip_ + 2];
    const double dist_penalty = 0.01 * x * x + (y - 2.0) * (y - 2.0);
    const double v1 = d->qvel[1], v2 = d->qvel[2];
    const double vel_penalty = 1e-3 * v1 * v1 + 5e-3 * v2 * v2;
    const double alive = 10.0;
    info[0] = alive;
    info[1] = -dist_penalty;
    info[2] = -vel_penalty;
    info[3] = d->qpos[0];
    info[4] = (d->qpos[0] - x_before) / dt(m);
    return {alive - dist_penalty - vel_penalty, y <= 1.0};
  }

 private:
  int tip_;
};

// ---------------------------------------------------------------------------------------------
// The registrations: the spec table of shared/spec/tasks.md, one entry per task with its spec,
// the observation size its definition gives for a compiled model, and how it binds.

int requireName(const mjModel* m, mjtObj type, const char* name, const TaskSpec& spec) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) {
    throw MujocoError("model " + spec.model_file + " has no " + (type == mjOBJ_BODY ? "body" : "site") + " named '" +
                      name + "', which " + spec.id + " needs");
  }
  return id;
}

// A task class whose constructor takes the spec only.
template <class T>
TaskRegistration simple(TaskSpec spec, int (*observation_size)(const mjModel*)) {
  return {std::move(spec), observation_size,
          [](const TaskSpec& s, const mjModel*) -> std::shared_ptr<const Task> { return std::make_shared<T>(s); }};
}

int planarObservation(const mjModel* m) { return (m->nq - 1) + m->nv; }
int humanoidObservation(const mjModel* m) {
  return (m->nq - 2) + m->nv + 10 * m->nbody + 6 * m->nbody + m->nv + 6 * m->nbody;
}

std::vector<TaskRegistration> builtinTasks() {
  using R = ResetNoise;
  return {
      simple<HopperTask>({"Hopper-v3", "hopper.xml", 4, 1000, R::kUniform, 5e-3, 11}, planarObservation),
      simple<Walker2dTask>({"Walker2d-v3", "walker2d.xml", 4, 1000, R::kUniform, 5e-3, 17}, planarObservation),
      simple<HalfCheetahTask>({"HalfCheetah-v3", "half_cheetah.xml", 5, 1000, R::kUniformNormal, 0.1, 17},
                              planarObservation),
      {{"Ant-v3", "ant.xml", 5, 1000, R::kUniformNormal, 0.1, 111},
       [](const mjModel* m) { return (m->nq - 2) + m->nv + 6 * m->nbody; },
       [](const TaskSpec& s, const mjModel* m) -> std::shared_ptr<const Task> {
         return std::make_shared<AntTask>(s, requireName(m, mjOBJ_BODY, "torso", s));
       }},
      simple<HumanoidTask>({"Humanoid-v3", "humanoid.xml", 5, 1000, R::kUniform, 1e-2, 376}, humanoidObservation),
      simple<HumanoidStandupTask>({"HumanoidStandup-v2", "humanoidstandup.xml", 5, 1000, R::kUniform, 1e-2, 376},
                                  humanoidObservation),
      simple<InvertedPendulumTask>({"InvertedPendulum-v2", "inverted_pendulum.xml", 2, 1000, R::kUniform, 0.01, 4},
                                   [](const mjModel* m) { return m->nq + m->nv; }),
      {{"InvertedDoublePendulum-v2", "inverted_double_pendulum.xml", 5, 1000, R::kUniformNormal, 0.1, 11},
       [](const mjModel* m) { return 1 + 2 * (m->nq - 1) + 2 * m->nv; },
       [](const TaskSpec& s, const mjModel* m) -> std::shared_ptr<const Task> {
         return std::make_shared<InvertedDoublePendulumTask>(s, requireName(m, mjOBJ_SITE, "tip", s));
       }},
  };
}

// The registry: the built-in tasks in the order of the spec, then those registerTask() added.
// A deque, so that the references findTaskSpec() hands out stay valid when a task is added.
struct Registry {
  std::mutex mutex;
  std::deque<TaskRegistration> tasks;
  Registry() {
    for (auto& r : builtinTasks()) tasks.push_back(std::move(r));
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

const TaskRegistration* findRegistration(const std::string& id) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& t : r.tasks)
    if (t.spec.id == id) return &t;
  return nullptr;
}

}  // namespace

void registerTask(TaskRegistration registration) {
  const TaskSpec& spec = registration.spec;
  if (spec.id.empty() || spec.model_file.empty()) {
    throw std::invalid_argument("registerTask: a task needs an id and a model_file");
  }
  if (!registration.observation_size || !registration.make) {
    throw std::invalid_argument("registerTask: task " + spec.id + " needs observation_size and make");
  }
  if (spec.frame_skip < 1 || spec.max_episode_steps < 1 || spec.observation_dim < 1) {
    throw std::invalid_argument("registerTask: task " + spec.id +
                                " needs frame_skip, max_episode_steps and observation_dim >= 1");
  }
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& t : r.tasks) {
    if (t.spec.id == spec.id) throw std::invalid_argument("registerTask: task " + spec.id + " is already registered");
  }
  r.tasks.push_back(std::move(registration));
}

std::vector<std::string> taskIds() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> ids;
  for (const auto& t : r.tasks) ids.push_back(t.spec.id);
  return ids;
}

const TaskSpec& findTaskSpec(const std::string& id) {
  if (const TaskRegistration* t = findRegistration(id)) return t->spec;
  std::string valid;
  for (const auto& v : taskIds()) valid += (valid.empty() ? "" : ", ") + v;
  throw std::invalid_argument("unknown task id '" + id + "'; valid ids: " + valid +
                              " (or a task file, *.yaml: docs/task_files.md)");
}

LoadedTask loadTask(const std::string& id, const std::string& model_dir) {
  // a task file describes its own task (task_file.hpp)
  if (isTaskFilePath(id)) return loadTaskFile(id);
  findTaskSpec(id);  // throws with the list of valid ids
  const TaskRegistration& reg = *findRegistration(id);
  const TaskSpec& spec = reg.spec;
  LoadedTask loaded;
  loaded.model = loadModel(model_dir + "/" + spec.model_file);
  const mjModel* m = loaded.model.get();
  // the observation layout is defined over the model's sizes: refuse a model that does not fit
  const int obs = reg.observation_size(m);
  if (obs != spec.observation_dim) {
    throw MujocoError("model " + spec.model_file + " gives a " + std::to_string(obs) + "-dimensional observation for " +
                      id + ", which has " + std::to_string(spec.observation_dim) + " (nq=" + std::to_string(m->nq) +
                      ", nv=" + std::to_string(m->nv) + ", nbody=" + std::to_string(m->nbody) + ")");
  }
  if (m->nu <= 0) throw MujocoError("model " + spec.model_file + " has no actuators");
  loaded.task = reg.make(spec, m);
  return loaded;
}

}  // namespace cemsac::env
