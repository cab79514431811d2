"""cemsac_sweep: experiments as sweeps of isolated training runs.

  spec      the sweep specification (SPEC.yaml): validation, arms, the runs' cross product and
            the configuration each run must have
  bagstate  a run's state read from its bag: finished, failed, interrupted, killed, missing
  runner    one isolated run (private ROS master, its own log folder, env server + trainer
            through train.launch) whose exit status is the trainer's real outcome
  local     the local engine: K runs at a time, progress display, clean Ctrl-C
  slurm     the slurm engine: one job array over a manifest, requeue on SIGTERM
  status    the state table of a sweep folder
  cli       the command-line tools: sweep, run_one, run_outcome
"""
