// InvertedPendulum-v2 (shared/spec/tasks.md): +1 per step; ends when the pole leaves
// |angle| <= 0.2 or the state is not finite.
#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

class InvertedPendulumTask : public Task {
 public:
  explicit InvertedPendulumTask(TaskSpec spec)
      : Task(std::move(spec), {"reward_survive", "x_position", "x_velocity"}) {}

  double trackedPosition(const mjModel*, const mjData* d) const override { return d->qpos[0]; }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    obs = put(obs, d->qpos, m->nq);
    put(obs, d->qvel, m->nv);
  }

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double*,
                                double* info) const override {
    const bool ok = allFinite(d->qpos, m->nq) && allFinite(d->qvel, m->nv) && std::abs(d->qpos[1]) <= 0.2;
    info[0] = 1.0;
    info[1] = d->qpos[0];
    info[2] = (d->qpos[0] - x_before) / dt(m);
    return {1.0, !ok};
  }
};

}  // namespace

TaskRegistration invertedPendulum() {
  return simpleRegistration<InvertedPendulumTask>(
      {"InvertedPendulum-v2", "inverted_pendulum.xml", 2, 1000, ResetNoise::kUniform, 0.01, 4},
      [](const mjModel* m) { return m->nq + m->nv; });
}

}  // namespace cemsac::env::builtin
