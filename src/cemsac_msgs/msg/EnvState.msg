# One environment step of one env slot, published on the env server's ~state topic.
#
# Published after every successful ~step and for every slot of a ~step_batch, in step order.
# observation: the observation *after* the step (task layout, see ~get_spec; SI units of the
#   MuJoCo model: metres, radians, m/s, rad/s, newtons).
# action: the action exactly as the client sent it (raw, not clamped; length action_dim).
# reward: the task reward of this step (sum of its components).
# terminated: the task's own termination (unhealthy state) ended the episode.
# truncated: the episode was cut without terminating: the 1000-step time limit, or a
#   diverging simulation (the ~episode message gives the reason).
# qpos, qvel: the slot's MuJoCo state after the step (nq and nv values, see ~get_spec): enough
#   to replay the motion from a bag (forward kinematics of qpos: state_view, render_bag).
Header header
uint32 env_index
uint32 episode          # episodes finished in this slot before this one (0-based)
uint32 episode_step     # 1-based index of this step within its episode
float64[] observation
float64[] action
float64 reward
bool terminated
bool truncated
float64[] qpos
float64[] qvel
