# The example robot of a task file (issue 24 section 1): CEM-SAC `reference_code` on
# WheeledCart-v0 (src/mujoco_env_server/models/examples/wheeled_cart.yaml, a planar two-wheeled
# cart of this project's own) with the example's trainer overrides, 3 seeds at 50,000 steps.
#   bash scripts/wheeled_cart_runs.sh      (runs this spec, copies the runs here, summarizes)
name: wheeled_cart
tasks: [../../../src/mujoco_env_server/models/examples/wheeled_cart.yaml]
arms:
  - name: cem_sac_reference_code
    algo: cem_sac
    profile: reference_code
    config: ../../../src/cemsac_ros/config/examples/wheeled_cart.yaml
seeds: 3
budget: 50000
threads: 1
env_slots: 5
