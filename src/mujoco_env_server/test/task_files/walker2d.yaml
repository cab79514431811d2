# Walker2d-v3 as a task file over the project's walker2d.xml (bit-identical: test_task_file).
id: Walker2dFromFile-v0
model: ../../models/walker2d.xml
frame_skip: 4
reset_noise: {distribution: uniform, scale: 5.0e-3}
reward:
  forward: {body: torso, axis: x, weight: 1.0}
  healthy: {body: torso, reward: 1.0, z_range: [0.8, 2.0], angle_range: [-1.0, 1.0]}
  ctrl_cost: {weight: 1.0e-3}
observation: {qpos_skip: 1, qvel_clip: 10}
