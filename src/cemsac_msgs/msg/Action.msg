# A policy's action for one observation: policy_node's ~action output.
# header: the observation's header (stamp and frame_id), unchanged.
# action: length action_dim, inside the trained task's action box.
# compute_seconds: how long the policy took for this action (the forward pass, in-process).
Header header
float64[] action
float64 compute_seconds
