# The cells of six_tasks.yaml (issue 19) that finish on a machine lent for a few hours: CEM-SAC
# and SAC on Hopper-v3, Walker2d-v3 and HalfCheetah-v3, seed 0, 1,000,000 counted steps, the
# default profile, fp32, two update threads, one run at a time. The runs are six_tasks' own
# (the same resolved configuration, so the same bits); only their order differs. On a 2-core
# machine a 1e6-step Humanoid-v3 CEM-SAC run measured about 100 counted steps/s past 100k steps
# (its run.log, 2026-12-24: 141,079 steps in 65 min), some 3 h for the rest: longer than such a
# machine is held, and an unfinished run is lost with the machine. The small tasks' networks
# update several times faster, so these finish in a session. The large tasks need a machine
# kept for their whole run (one 2-core machine for about 3-7 h a run, or Slurm:
# docs/sweeps.md) with six_tasks.yaml.
#   rosrun cemsac_ros sweep run config/sweeps/six_tasks_small.yaml --out /work/sweeps/six_tasks_small
# finished bags go to docs/results/six_tasks/ with
#   scripts/collect_runs.py docs/results/six_tasks /work/sweeps/six_tasks_small
name: six_tasks_small
tasks: [Hopper-v3, Walker2d-v3, HalfCheetah-v3]
arms:
  - algo: cem_sac
  - algo: sac
seeds: [0]
budget: 1000000
threads: 2
env_slots: 5
