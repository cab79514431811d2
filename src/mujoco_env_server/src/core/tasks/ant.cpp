// Ant-v3 (shared/spec/tasks.md): forward progress of the torso body's xpos; contact forces
// clipped to [-1, 1] in the observation and the contact cost (zero in benchmark mode, where
// cfrc_ext is never computed).
#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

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

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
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

}  // namespace

TaskRegistration ant() {
  return {{"Ant-v3", "ant.xml", 5, 1000, ResetNoise::kUniformNormal, 0.1, 111},
          [](const mjModel* m) { return (m->nq - 2) + m->nv + 6 * m->nbody; },
          [](const TaskSpec& s, const mjModel* m) -> std::shared_ptr<const Task> {
            return std::make_shared<AntTask>(s, requireName(m, mjOBJ_BODY, "torso", s));
          }};
}

}  // namespace cemsac::env::builtin
