// The benchmark tasks: observation, reward, termination and reset noise of each Gym MuJoCo
// task, exactly as shared/spec/tasks.md defines them (gym 0.19, mujoco-py 2.0).
//
// A Task is stateless logic over a (model, data) pair: it never steps the simulation. The env
// slot (env_slot.hpp) sets ctrl, calls mj_step frame_skip times and then asks the task for the
// reward and the observation, reading derived quantities (xpos, xipos, cinert, cvel, cfrc_ext,
// ...) as mj_step left them, without an extra mj_forward, as the benchmark does.
#pragma once

#include <mujoco/mujoco.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cemsac_common/rng.hpp"
#include "mujoco_env_server/mujoco_runtime.hpp"

namespace cemsac::env {

// How cfrc_ext (contact forces in Ant/Humanoid/HumanoidStandup observations and contact
// costs) is filled.
enum class ContactForces {
  kBenchmark,  // as the published benchmark ran: never computed, so always zero
  kComputed,   // mj_rnePostConstraint after the last substep (gym v4 behaviour)
};
std::string toString(ContactForces mode);
// Parses "benchmark" or "computed"; throws std::invalid_argument naming the allowed values.
ContactForces parseContactForces(const std::string& text);

// The reset noise families of the Gym tasks.
enum class ResetNoise {
  kUniform,        // qpos += U(-s, s), qvel += U(-s, s)
  kUniformNormal,  // qpos += U(-s, s), qvel += s * N(0, 1)
};

// The static description of a task.
struct TaskSpec {
  std::string id;          // e.g. "Hopper-v3"
  std::string model_file;  // file name inside modelDirectory(), e.g. "hopper.xml"
  int frame_skip = 1;
  int max_episode_steps = 1000;
  ResetNoise reset_noise = ResetNoise::kUniform;
  double reset_noise_scale = 0.0;
  int observation_dim = 0;  // checked against the compiled model when the task binds
};

// What Task::evaluate() decides of one env step: its reward and whether the task ends the
// episode (the env slot adds the time limit and divergence: StepResult, env_slot.hpp).
struct RewardAndTermination {
  double reward = 0.0;
  bool terminated = false;
};

class Task {
 public:
  virtual ~Task() = default;

  const TaskSpec& spec() const { return spec_; }
  int observationDim() const { return spec_.observation_dim; }

  // The position whose change over a step makes the forward reward (qpos[0], the torso's
  // xpos, or the mass centre), read from data as it stands.
  virtual double trackedPosition(const mjModel* m, const mjData* d) const = 0;

  // Writes observationDim() values.
  virtual void observe(const mjModel* m, const mjData* d, double* obs) const = 0;

  // Reward and termination after a step that started at tracked position x_before with
  // the raw action `action` (actionDim values). Writes infoKeys().size() values to info:
  // the reward components, then x_position and x_velocity.
  virtual RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
                                        double* info) const = 0;

  // Names of the info values of evaluate(), constant per task.
  const std::vector<std::string>& infoKeys() const { return info_keys_; }

  // Adds the task's reset noise to qpos (nq values) and qvel (nv values), drawing all qpos
  // noise first, then all qvel noise (numpy's order in gym).
  void addResetNoise(const mjModel* m, Rng& rng, double* qpos, double* qvel) const;

 protected:
  Task(TaskSpec spec, std::vector<std::string> info_keys) : spec_(std::move(spec)), info_keys_(std::move(info_keys)) {}
  double dt(const mjModel* m) const { return m->opt.timestep * spec_.frame_skip; }

 private:
  TaskSpec spec_;
  std::vector<std::string> info_keys_;
};

// One task of the registry: everything the registry knows of it, in one place.
//
// Adding a built-in task is one new file in src/core/tasks/ (a Task subclass and a function
// returning its TaskRegistration, as tasks/hopper.cpp), that function's declaration in
// tasks/task_helpers.hpp, and one line in builtinTasks() (src/core/task_registry.cpp); a
// program or a test may also add one at run time with registerTask(), as
// test/test_task_registry.cpp does. docs/extending.md, "A task", has the worked example; a task
// that the fixed vocabulary of a task file (docs/task_files.md) covers needs no C++ at all.
struct TaskRegistration {
  TaskSpec spec;  // id, model file (inside modelDirectory()), frame skip, limit, reset noise, obs size
  // The observation size the task's definition gives for a compiled model; loadTask() refuses
  // a model for which it differs from spec.observation_dim.
  std::function<int(const mjModel* m)> observation_size;
  // Binds the task to a compiled model (resolves body and site ids; throws MujocoError naming
  // what the model lacks).
  std::function<std::shared_ptr<const Task>(const TaskSpec& spec, const mjModel* m)> make;
};

// Adds a task after those already registered. Throws std::invalid_argument for an id that is
// taken, an empty id or model file, missing functions or sizes below 1. Thread-safe.
void registerTask(TaskRegistration registration);

// The ids of every registered task: the built-in ones in the order of the spec, then the ones
// registerTask() added, in that order. (`rosrun mujoco_env_server env_server --list-tasks`
// prints them, one per line: the list that the Python tools and the launch checks read.)
std::vector<std::string> taskIds();

// The spec of a registered task id. Throws std::invalid_argument listing the valid ids.
const TaskSpec& findTaskSpec(const std::string& id);

// A compiled task: the shared const model and the task logic bound to it.
struct LoadedTask {
  ModelPtr model;
  std::shared_ptr<const Task> task;
};

// Loads the task's model from model_dir and binds the task to it (resolves body and site ids,
// checks nq/nv/nu and the observation size against the spec). `id` may also be the path of a
// task file (*.yaml, *.yml: task_file.hpp), which names its own model. Throws
// std::invalid_argument for an unknown id, TaskFileError for a bad task file and MujocoError
// for a model that is missing or does not fit the task.
LoadedTask loadTask(const std::string& id, const std::string& model_dir = modelDirectory());

}  // namespace cemsac::env
