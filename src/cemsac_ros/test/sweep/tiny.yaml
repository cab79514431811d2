# The tests' tiny sweep: InvertedPendulum-v2, CEM and SAC, two seeds, a few thousand steps, so
# that every run takes seconds on a 2-core machine. Small networks and a short SAC warm-up
# (still crossed, so that updates run); two evaluation episodes per learning-curve point.
name: tiny
tasks: [InvertedPendulum-v2]
algorithms: [cem, sac]
profiles: [paper]    # the arms cem_paper and sac_paper (SAC's warm-up is set below)
seeds: 2
budget: 2500
threads: 1
env_slots: 2
overrides:
  cem:
    population: 4
    eval_episodes: 2
    hidden: [16, 16]
  sac:
    warmup_steps: 300
    learning_starts: 256
    hidden: [32, 32]
    batch_size: 64
    eval_every: 500
    eval_episodes: 2
slurm:
  cpus_per_task: 1
  max_parallel: 2
  time: "00:10:00"
  signal_seconds: 60
