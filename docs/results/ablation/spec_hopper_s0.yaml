# Hopper-v3 seed 0, the two one-change arms of config/sweeps/ablation.yaml that helped most on
# HalfCheetah-v3 (seed 0: warmup_10k 5461, stochastic_fitness 4762, against 3667) (the paper arm is
# table3_reduced's cem_sac_paper s0, same configuration and seed). The arms name
# `profile: paper` explicitly: each is one change from that profile, whatever the default is.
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
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "08:00:00"
