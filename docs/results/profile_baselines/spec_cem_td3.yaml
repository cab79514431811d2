# The baselines in the reference_code profile, beside table3_reduced's `paper` runs, for the
# default-profile switch (docs/deviations.md "Which profile is the default"). SAC is the arm the
# switch changes most (alpha 0.05 -> 0.2); CEM and CEM-TD3 change only their variance rule, the
# order of the noise and decay steps and evaluation logging. Same seeds, budget and backend rule
# as table3_reduced (3 seeds, 100,000 steps). This file: CEM-TD3.
#   rosrun cemsac_ros sweep run docs/results/profile_baselines/spec_cem_td3.yaml --out DIR --workers 1
name: profile_baselines_cem_td3
tasks: [Hopper-v3, HalfCheetah-v3]
arms:
  - algo: cem_td3
    profile: reference_code
seeds: [0, 1, 2]
budget: 100000
threads: 1
env_slots: 5
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "08:00:00"
  signal_seconds: 300
