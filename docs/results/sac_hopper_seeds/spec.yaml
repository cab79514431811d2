# SAC, the yardstick (issue 19 section 2): seeds 3-7 of SAC reference_code on Hopper-v3 at
# 100,000 steps, beside seeds 0-2 in docs/results/profile_baselines/, so that 8 seeds can be
# tested against Tianshou's published SAC there (2614 +- 991, 10 seeds). Same configuration,
# budget and backend rule as those three.
#   rosrun cemsac_ros sweep run docs/results/sac_hopper_seeds/spec.yaml --out /work/sweeps/sac_hopper_seeds --workers 2
name: sac_hopper_seeds
tasks: [Hopper-v3]
arms:
  - algo: sac
    profile: reference_code
seeds: [3, 4, 5, 6, 7]
budget: 100000
threads: 1
env_slots: 5
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "08:00:00"
  signal_seconds: 300
