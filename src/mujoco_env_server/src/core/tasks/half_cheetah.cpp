// HalfCheetah-v3 (shared/spec/tasks.md): never terminates, no velocity clipping, control cost 0.1.
#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

class HalfCheetahTask : public Task {
 public:
  explicit HalfCheetahTask(TaskSpec spec)
      : Task(std::move(spec), {"reward_run", "reward_ctrl", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    obs = put(obs, d->qpos + 1, m->nq - 1);
    put(obs, d->qvel, m->nv);
  }

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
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

}  // namespace

TaskRegistration halfCheetah() {
  return simpleRegistration<HalfCheetahTask>(
      {"HalfCheetah-v3", "half_cheetah.xml", 5, 1000, ResetNoise::kUniformNormal, 0.1, 17}, planarObservation);
}

}  // namespace cemsac::env::builtin
