# An observation for a policy: policy_node's ~observation input (one action is published on
# ~action for each). header.stamp is the time the observation was taken; the action carries it
# back unchanged, so a robot's controller matches actions to observations (and measures the
# round trip) without a clock of its own.
# observation: the task's observation vector, length observation_dim of the env it trained on.
Header header
float64[] observation
