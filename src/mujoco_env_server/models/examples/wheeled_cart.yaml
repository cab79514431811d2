# WheeledCart-v0: the example robot of docs/task_files.md, a planar two-wheeled cart with a mast
# (wheeled_cart.xml, beside this file). It is paid for driving forward and for staying upright;
# tipping over (a pitch beyond +-0.6 rad) ends the episode.
#   rosrun mujoco_env_server env_server _task_file:=wheeled_cart.yaml
#   roslaunch cemsac_ros train.launch env:=$(rospack find mujoco_env_server)/models/examples/wheeled_cart.yaml
id: WheeledCart-v0
model: wheeled_cart.xml            # relative to this file
frame_skip: 4                      # dt = 4 x 0.005 s = 0.02 s
max_episode_steps: 250             # 5 s
reset_noise: {distribution: uniform, scale: 0.01}
reward:
  forward: {body: chassis, axis: x, weight: 1.0}   # the rootx slider's velocity, m/s
  healthy:
    body: chassis
    reward: 0.5
    angle_range: [-0.6, 0.6]       # the rooty hinge (pitch), rad
    z_range: [0.05, 0.5]           # the rootz slider: on the ground, not launched
    terminate: true
  ctrl_cost: {weight: 0.05}
observation:
  qpos_skip: 1                     # everything but x: z, pitch, both wheel angles
  qvel_clip: 20
