# The fitness of one evaluated individual, published on /cemsac/fitness.
#
# generation: 0-based generation of the trainer (SAC baseline: the evaluation round).
# index: position of the individual in its generation's population (0-based).
# origin: "cem" for a sample of the CEM distribution, "rl" for an actor after RL training
#   (CEM-SAC's trained clones, CEM-TD3's trained half), "elite" for the previous generation's
#   best kept by elitism, "mean" for an evaluation of the mean policy.
# fitness: undiscounted episode return of the evaluation episode.
# episode_length: env steps of that episode.
# total_steps: interaction steps counted towards the budget so far, including this episode
#   when it is counted.
Header header
uint32 generation
uint32 index
string origin
float64 fitness
uint32 episode_length
uint64 total_steps
