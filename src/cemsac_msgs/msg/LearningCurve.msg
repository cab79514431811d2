# One point of the learning curve, published on /cemsac/learning_curve.
#
# One message per evaluation point: after each generation (CEM, CEM-SAC, CEM-TD3: the mean
# policy mu) or every eval_every counted steps (SAC: the current policy). The evaluation
# episodes are deterministic, not counted in total_steps and not stored in the replay buffer.
# total_steps: interaction steps counted so far (the x axis of the paper's Fig. 2).
# wall_time: seconds since the run started (monotonic clock; includes resumed runs' time).
# return_*: statistics of the evaluation episodes' undiscounted returns.
# best_fitness: the best individual fitness seen in the run so far (NaN for SAC).
# cem_std_mean: mean over the genome of the CEM standard deviation sqrt(var) (NaN for SAC).
# critic_loss, actor_loss, alpha, entropy: the latest SAC/TD3 update statistics (NaN before
#   the first update; TD3 has no alpha/entropy: NaN).
Header header
uint64 total_steps
uint32 generation
float64 wall_time
float64 return_mean
float64 return_std
float64 return_min
float64 return_max
uint32 num_episodes
float64 best_fitness
float64 cem_std_mean
float64 critic_loss
float64 actor_loss
float64 alpha
float64 entropy
