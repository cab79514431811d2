# Hopper-v3 written as a task file over the project's own hopper.xml: test_task_file checks that
# it steps bit for bit like the built-in Hopper-v3 (shared/spec/tasks.md).
id: HopperFromFile-v0
model: ../../models/hopper.xml
frame_skip: 4
max_episode_steps: 1000
reset_noise: {distribution: uniform, scale: 5.0e-3}
reward:
  forward: {body: torso, axis: x, weight: 1.0}       # qpos of the rootx slider
  healthy:
    body: torso
    reward: 1.0
    terminate: true
    z_range: [0.7, .inf]                            # qpos of the rootz slider
    angle_range: [-0.2, 0.2]                        # qpos of the rooty hinge
    state_range: [-100, 100]                        # gym's healthy_state_range over state[2:]
    state_skip: 2
  ctrl_cost: {weight: 1.0e-3}
observation:
  qpos_skip: 1
  qvel_clip: 10
