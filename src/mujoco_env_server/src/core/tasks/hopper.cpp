// Hopper-v3 (shared/spec/tasks.md): a planar one-legged hopper; healthy while the state stays
// inside (-100, 100), the torso above 0.7 and its angle inside (-0.2, 0.2).
#include "task_helpers.hpp"

namespace cemsac::env::builtin {
namespace {

class HopperTask : public PlanarLegTask {
 public:
  using PlanarLegTask::PlanarLegTask;

 protected:
  bool healthy(const mjModel* m, const mjData* d) const override {
    // state_vector()[2:] = qpos[2:] and all of qvel, each strictly inside (-100, 100)
    for (int i = 2; i < m->nq; ++i)
      if (!(-100.0 < d->qpos[i] && d->qpos[i] < 100.0)) return false;
    for (int i = 0; i < m->nv; ++i)
      if (!(-100.0 < d->qvel[i] && d->qvel[i] < 100.0)) return false;
    const double z = d->qpos[1], angle = d->qpos[2];
    return 0.7 < z && -0.2 < angle && angle < 0.2;
  }
};

}  // namespace

TaskRegistration hopper() {
  return simpleRegistration<HopperTask>({"Hopper-v3", "hopper.xml", 4, 1000, ResetNoise::kUniform, 5e-3, 11},
                                        planarObservation);
}

}  // namespace cemsac::env::builtin
