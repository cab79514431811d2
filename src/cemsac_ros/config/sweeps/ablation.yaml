# One-change ablations of CEM-SAC: each arm changes one aspect of the `paper` profile to the
# published code's choice (docs/deviations.md lists them; the keys and values come from
# `rosrun cemsac_ros cemsac_trainer --print-defaults cem_sac paper` vs `... reference_code`),
# on Hopper-v3 and HalfCheetah-v3, 3 seeds, 100,000 steps, like table3_reduced.yaml (whose
# cem_sac_paper and cem_sac_reference_code runs are the two ends). 8 arms x 2 tasks x 3 seeds.
# summarize_runs / plot_runs label the runs by arm. Every arm names `profile: paper` (the
# profile it is one change from), whatever the default profile is.
name: ablation
tasks: [Hopper-v3, HalfCheetah-v3]
seeds: 3
budget: 100000
threads: 1
env_slots: 5
arms:
  - name: paper                  # the baseline: the paper profile unchanged
    algo: cem_sac
    profile: paper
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
  - name: warmup_10k             # 10k uniform random steps first, not counted
    algo: cem_sac
    profile: paper
    overrides: {warmup_steps: 10000, warmup_counted: false}
  - name: stochastic_fitness     # CEM and scoring episodes sample actions
    algo: cem_sac
    profile: paper
    overrides: {cem_eval_stochastic: true}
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
