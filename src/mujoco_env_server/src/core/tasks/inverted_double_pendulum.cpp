// InvertedDoublePendulum-v2 (shared/spec/tasks.md): alive bonus 10 minus the tip's distance from
// (0, 2) and joint velocity penalties; ends when the tip's height drops to 1 or below.
#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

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

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double*,
                                double* info) const override {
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

}  // namespace

TaskRegistration invertedDoublePendulum() {
  return {{"InvertedDoublePendulum-v2", "inverted_double_pendulum.xml", 5, 1000, ResetNoise::kUniformNormal, 0.1, 11},
          [](const mjModel* m) { return 1 + 2 * (m->nq - 1) + 2 * m->nv; },
          [](const TaskSpec& s, const mjModel* m) -> std::shared_ptr<const Task> {
            return std::make_shared<InvertedDoublePendulumTask>(s, requireName(m, mjOBJ_SITE, "tip", s));
          }};
}

}  // namespace cemsac::env::builtin
