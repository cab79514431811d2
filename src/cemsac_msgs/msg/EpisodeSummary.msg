# One finished episode of one env slot, published on the env server's ~episode topic.
#
# return_: the undiscounted sum of rewards of the episode. (The field is spelled `return_`
#   because `return` is a keyword in both C++ and Python; genpy would rename it to `return_`
#   in Python anyway, so Python clients read msg.return_ either way.)
# length: number of env steps in the episode.
# terminated / truncated: as in EnvState; exactly one of them is true.
# reason: why the episode ended: "terminated" (the task's health check failed),
#   "time_limit" (1000 steps), or "diverged: ..." (MuJoCo warned of a bad or non-finite
#   state; the text names the warning).
# kind: empty when the env server publishes it; in a run bag, what the trainer ran the episode
#   for: "warmup", "cem" (a CEM sample's fitness), "rl_train" (SAC training), "rl_score" (the
#   fitness of a trained actor), "train" (the SAC baseline), "eval" (learning-curve evaluation).
Header header
uint32 env_index
uint32 episode
float64 return_
uint32 length
bool terminated
bool truncated
string reason
string kind
