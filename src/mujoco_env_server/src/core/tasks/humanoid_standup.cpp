// HumanoidStandup-v2 (shared/spec/tasks.md): reward for height qpos[2] divided by the physics
// timestep (not dt), never terminates; x_position/x_velocity report qpos[0] for diagnostics only.
#include <iterator>

#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

// gym's info keys of this task, in its order (reward_impact before reward_alive, unlike Humanoid-v3)
const char* const kInfoKeys[] = {"reward_linup", "reward_quadctrl", "reward_impact",
                                 "reward_alive", "x_position",      "x_velocity"};

class HumanoidStandupTask : public Task {
 public:
  explicit HumanoidStandupTask(TaskSpec spec) : Task(std::move(spec), {std::begin(kInfoKeys), std::end(kInfoKeys)}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override { observeHumanoid(m, d, obs); }

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double*,
                                double* info) const override {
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

}  // namespace

TaskRegistration humanoidStandup() {
  return simpleRegistration<HumanoidStandupTask>(
      {"HumanoidStandup-v2", "humanoidstandup.xml", 5, 1000, ResetNoise::kUniform, 1e-2, 376}, humanoidObservation);
}

}  // namespace cemsac::env::builtin
