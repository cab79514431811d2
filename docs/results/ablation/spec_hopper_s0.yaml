# Hopper-v3 seed 0, all seven one-change arms of config/sweeps/ablation.yaml (the paper arm is
# table3_reduced's cem_sac_paper s0, same configuration and seed). warmup_10k and
# stochastic_fitness, the two that helped most on HalfCheetah-v3, ran first (2026-12-20); the other
# five ran on 2026-12-21 into the same folder. The arms name `profile: paper` explicitly: each is
# one change from that profile, whatever the default is.
# Run: rosrun cemsac_ros sweep run docs/results/ablation/spec_hopper_s0.yaml --out DIR --workers 1
name: ablation
tasks: [Hopper-v3]
seeds: [0]
budget: 100000
threads: 1
env_slots: 5
arms:
  - name: warmup_10k             # 10k uniform random steps first, not counted
    algo: cem_sac
    profile: paper
    overrides: {warmup_steps: 10000, warmup_counted: false}
  - name: stochastic_fitness     # CEM and scoring episodes sample actions
    algo: cem_sac
    profile: paper
    overrides: {cem_eval_stochastic: true}
  - name: variance_cemrl_code    # the CEM-RL code's variance update (an extra 1/Ne)
    algo: cem_sac
    profile: paper
    overrides: {variance_rule: cemrl_code}
  - name: stop_blocks            # stop an actor's training per 3-episode block at 1.3 x f_CEM
    algo: cem_sac
    profile: paper
    overrides: {stop_rule: blocks, block_episodes: 3, block_factor: 1.3}
  - name: alpha_0.2              # the code's entropy coefficient
    algo: cem_sac
    profile: paper
    overrides: {alpha: 0.2}
  - name: schedule_reference_code   # the code's update schedule: 1 update/step, 2 after 100k counted steps
    algo: cem_sac
    profile: paper
    overrides: {updates_per_step: 1, updates_per_step_late: 2, late_trigger: counted_steps,
                late_trigger_value: 100000}
  - name: no_elitism             # the code keeps no elite of the previous generation
    algo: cem_sac
    profile: paper
    overrides: {elitism: false}
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "08:00:00"
