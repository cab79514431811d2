# The paper's experiment at its budget, one seed (issue 19): the six MuJoCo tasks x CEM-SAC, SAC,
# CEM-TD3 and CEM, seed 0, 1,000,000 counted steps, the default profile (reference_code: the
# published code's defaults, budget counted and updates switched as that code does; not
# necessarily what produced Table III, docs/deviations.md), fp32 (bf16's learning parity on a
# large task is not shown). The order is the question's: CEM-SAC and SAC on Humanoid-v3 and
# Ant-v3 first (the scalability claim), then Walker2d-v3 and HumanoidStandup-v2, then Hopper-v3
# and HalfCheetah-v3; then CEM-TD3 and CEM everywhere (priority 1). On a 2-core workstation:
#   rosrun cemsac_ros sweep run config/sweeps/six_tasks.yaml --out /work/sweeps/six_tasks
# runs one run at a time on both cores (threads: 2, so --workers defaults to 1). Two 1-thread
# runs side by side cost the same core-hours, but each takes twice as long (a 1e6-step
# Humanoid-v3 run about 2.5-3.2 h instead of 1.4-1.8 h, docs/benchmarks.md): on a machine that is
# lent for a few hours at a time, and whose unfinished runs are lost with it, one run at a time
# is what finishes the large tasks.
# (it resumes what was left); finished bags go to docs/results/six_tasks/ with
#   scripts/collect_runs.py docs/results/six_tasks /work/sweeps/six_tasks
name: six_tasks
tasks: [Humanoid-v3, Ant-v3, Walker2d-v3, HumanoidStandup-v2, Hopper-v3, HalfCheetah-v3]
arms:
  - algo: cem_sac
  - algo: sac
  - algo: cem_td3
    priority: 1
  - algo: cem
    priority: 1
seeds: [0]
budget: 1000000
threads: 2           # two update threads per run, one run at a time (see above)
env_slots: 5
slurm:
  cpus_per_task: 2
  mem: 8G            # a Humanoid-v3 replay buffer of 1e6 transitions is about 3 GB
  time: "48:00:00"
  signal_seconds: 600
