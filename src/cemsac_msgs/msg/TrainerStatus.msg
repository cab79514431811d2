# Progress of a training run for humans, published on /cemsac/status (about once a second
# and at every generation end).
#
# total_steps / budget: interaction steps counted so far and the run's budget.
# steps_per_second: counted interaction steps per wall-clock second over the recent window.
# eta_seconds: projected seconds until the budget is used (NaN when unknown).
# phase: what the trainer is doing now: "warmup", "cem_eval", "rl_train", "mean_eval", ...
# summary: the one-line progress summary that the node also logs.
Header header
string algo
string env_id
uint32 generation
uint64 total_steps
uint64 budget
float64 steps_per_second
float64 updates_per_second
float64 eta_seconds
string phase
string summary
