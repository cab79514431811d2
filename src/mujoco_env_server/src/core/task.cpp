#include "mujoco_env_server/task.hpp"

#include <stdexcept>

namespace cemsac::env {

std::string toString(ContactForces mode) { return mode == ContactForces::kComputed ? "computed" : "benchmark"; }

ContactForces parseContactForces(const std::string& text) {
  if (text == "benchmark") return ContactForces::kBenchmark;
  if (text == "computed") return ContactForces::kComputed;
  throw std::invalid_argument(
      "contact_forces must be 'benchmark' (cfrc_ext stays zero, as the published "
      "benchmark ran) or 'computed' (mj_rnePostConstraint, as gym v4); got '" +
      text + "'");
}

void Task::addResetNoise(const mjModel* m, Rng& rng, double* qpos, double* qvel) const {
  const double s = spec_.reset_noise_scale;
  for (int i = 0; i < m->nq; ++i) qpos[i] += rng.uniform(-s, s);
  if (spec_.reset_noise == ResetNoise::kUniform) {
    for (int i = 0; i < m->nv; ++i) qvel[i] += rng.uniform(-s, s);
  } else {
    for (int i = 0; i < m->nv; ++i) qvel[i] += s * rng.normal();
  }
}

}  // namespace cemsac::env
