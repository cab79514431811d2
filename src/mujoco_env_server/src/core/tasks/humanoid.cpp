// Humanoid-v3 (shared/spec/tasks.md): forward progress of the mass centre (xipos weighted by
// body mass), weight 1.25; control cost on data.ctrl (the raw action as set); contact cost
// capped at 10.
#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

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

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double*,
                                double* info) const override {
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

}  // namespace

TaskRegistration humanoid() {
  return simpleRegistration<HumanoidTask>({"Humanoid-v3", "humanoid.xml", 5, 1000, ResetNoise::kUniform, 1e-2, 376},
                                          humanoidObservation);
}

}  // namespace cemsac::env::builtin
