# The paper's experiment (Table III, Fig. 2): the six MuJoCo tasks, CEM-SAC and its three
# baselines in the default profile, reference_code (the published code's defaults; not known to
# be what produced Table III: docs/deviations.md "What produced Table III"), 30 seeds, 1e6 interaction steps each: 720 runs of several
# hours each (docs/benchmarks.md has the projection). Run it on a cluster:
#   rosrun cemsac_ros sweep run config/sweeps/table3.yaml --out /shared/cemsac/table3 --engine slurm
# and analyse it with summarize_runs / plot_runs on the same folder.
name: table3
tasks: [Hopper-v3, Walker2d-v3, HalfCheetah-v3, Ant-v3, Humanoid-v3, HumanoidStandup-v2]
algorithms: [cem_sac, sac, cem, cem_td3]
profiles: [reference_code]
seeds: 30            # seeds 0..29
budget: 1000000
threads: 1           # per gradient update
env_slots: 5         # env server slots (the population is evaluated over them)
slurm:
  cpus_per_task: 2   # the trainer's update thread and the env server
  mem: 8G            # a 1e6-transition replay buffer, also stored in each checkpoint
  time: "24:00:00"   # longer runs stop before the limit and requeue themselves
  signal_seconds: 600
  max_parallel: 100
