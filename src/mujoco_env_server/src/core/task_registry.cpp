// The task registry (task.hpp): the built-in tasks, one file each under tasks/, then those that
// registerTask() adds; ids, specs and loading go through it.
#include <deque>
#include <mutex>
#include <stdexcept>

#include "mujoco_env_server/task.hpp"
#include "mujoco_env_server/task_file.hpp"
#include "tasks/task_helpers.hpp"

namespace cemsac::env {
namespace {

// The built-in tasks in the order of the spec table of shared/spec/tasks.md. Adding one: its file
// in tasks/ (a Task subclass and a function returning its TaskRegistration, declared in
// tasks/task_helpers.hpp) and one line here.
std::vector<TaskRegistration> builtinTasks() {
  return {
      builtin::hopper(),   builtin::walker2d(),        builtin::halfCheetah(),      builtin::ant(),
      builtin::humanoid(), builtin::humanoidStandup(), builtin::invertedPendulum(), builtin::invertedDoublePendulum(),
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
