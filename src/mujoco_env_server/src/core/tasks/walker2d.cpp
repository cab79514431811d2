// Walker2d-v3 (shared/spec/tasks.md): a planar two-legged walker; healthy while the torso is
// between 0.8 and 2.0 high and its angle inside (-1, 1).
#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

class Walker2dTask : public PlanarLegTask {
 public:
  using PlanarLegTask::PlanarLegTask;

 protected:
  bool healthy(const mjModel*, const mjData* d) const override {
    const double z = d->qpos[1], angle = d->qpos[2];
    return 0.8 < z && z < 2.0 && -1.0 < angle && angle < 1.0;
  }
};

}  // namespace

TaskRegistration walker2d() {
  return simpleRegistration<Walker2dTask>({"Walker2d-v3", "walker2d.xml", 4, 1000, ResetNoise::kUniform, 5e-3, 17},
                                          planarObservation);
}

}  // namespace cemsac::env::builtin
