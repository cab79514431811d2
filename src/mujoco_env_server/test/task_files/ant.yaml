# Ant-v3 as a task file over the project's ant.xml (bit-identical over the test's trajectories:
# test_task_file; the healthy z range is open here and closed in Ant-v3, which differs only at
# exactly z = 0.2 or z = 1.0).
id: AntFromFile-v0
model: ../../models/ant.xml
frame_skip: 5
reset_noise: {distribution: uniform_normal, scale: 0.1}
reward:
  forward: {body: torso, axis: x, weight: 1.0, position: frame}
  healthy: {body: torso, reward: 1.0, z_range: [0.2, 1.0]}
  ctrl_cost: {weight: 0.5}
  contact_cost: {weight: 5.0e-4, clip: [-1, 1]}
observation: {qpos_skip: 2, cfrc_ext: true, cfrc_ext_clip: [-1, 1]}
