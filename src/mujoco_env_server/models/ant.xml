<!--
  ant: a four-legged robot (a ball torso, four legs of hip link and ankle link) that learns to
  walk forward in 3-D.

  Reproduces the Gym Ant-v3 benchmark model (gym 0.19, envs/mujoco/assets/ant.xml, OpenAI,
  MIT): the same bodies, joints, geoms and actuators, in the same order, with the published
  numbers. test/test_model_conformance.cpp proves that both compile to the same mjModel and
  simulate bit for bit alike; only the look (textures, colours, light) differs.

  Units: SI (m, kg, s, N, N m); joint ranges in degrees (compiler angle="degree").
  Coordinates: local: each position is relative to the parent body's frame. z points up; the
  legs point along the diagonals of the x-y plane.
  Masses and inertias come from the geoms (a light material: density 5, inertiafromgeom).

  qpos (15): root free joint (x y z, then quaternion w x y z), then hip_1, ankle_1, hip_2,
  ankle_2, hip_3, ankle_3, hip_4, ankle_4. qvel (14): root linear and angular velocity, then
  the eight hinges. Gym's <custom> init_qpos is left out: gym ignores it (init_qpos = qpos0).
  ctrl (8), each in [-1, 1], gear 150: hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3,
  ankle_3 (this order, as published).
-->
<mujoco model="ant">
  <compiler inertiafromgeom="true" angle="degree" coordinate="local"/>
  <option timestep="0.01" integrator="RK4"/>

  <default>
    <!-- contacts: the floor touches the robot, the robot does not touch itself (conaffinity 0);
         1 cm margin, sliding friction only (condim 3) -->
    <geom contype="1" conaffinity="0" condim="3" density="5" friction="1 0.5 0.5" margin="0.01"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="150"/>

    <!-- the robot: capsules of radius 8 cm; limited hinges with unit armature and damping -->
    <default class="ant">
      <joint type="hinge" limited="true" armature="1" damping="1"/>
      <geom type="capsule" size="0.08" rgba="0.8 0.6 0.4 1"/>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" width="100" height="100" rgb1="1 1 1" rgb2="0 0 0"/>
    <texture name="grid" type="2d" builtin="checker" width="100" height="100" rgb1="0 0 0" rgb2="0.8 0.8 0.8"/>
    <material name="grid" texture="grid" texrepeat="60 60" specular="1" shininess="1" reflectance="0.5"/>
  </asset>

  <worldbody>
    <light directional="true" pos="0 0 1.3" dir="0 0 -1" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <!-- floor: z = 0; touches the robot (conaffinity 1) -->
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1" condim="3" material="grid"/>

    <!-- torso: a ball of radius 0.25, 0.75 m up, free in space -->
    <body name="torso" childclass="ant" pos="0 0 0.75">
      <camera name="track" mode="trackcom" xyaxes="1 0 0 0 0 1" pos="0 -3 0.3"/>
      <geom name="torso_geom" type="sphere" size="0.25" pos="0 0 0"/>
      <joint name="root" type="free" pos="0 0 0" limited="false" margin="0.01" armature="0" damping="0"/>

      <!-- front left leg (+x +y): fixed aux link, hip about z (+-30), ankle about (-1 1 0), 30 to 70 -->
      <body name="front_left_leg">
        <geom name="aux_1_geom" fromto="0 0 0 0.2 0.2 0"/>
        <body name="aux_1" pos="0.2 0.2 0">
          <joint name="hip_1" axis="0 0 1" pos="0 0 0" range="-30 30"/>
          <geom name="left_leg_geom" fromto="0 0 0 0.2 0.2 0"/>
          <body pos="0.2 0.2 0">
            <joint name="ankle_1" axis="-1 1 0" pos="0 0 0" range="30 70"/>
            <geom name="left_ankle_geom" fromto="0 0 0 0.4 0.4 0"/>
          </body>
        </body>
      </body>

      <!-- front right leg (-x +y): ankle about (1 1 0), -70 to -30 -->
      <body name="front_right_leg">
        <geom name="aux_2_geom" fromto="0 0 0 -0.2 0.2 0"/>
        <body name="aux_2" pos="-0.2 0.2 0">
          <joint name="hip_2" axis="0 0 1" pos="0 0 0" range="-30 30"/>
          <geom name="right_leg_geom" fromto="0 0 0 -0.2 0.2 0"/>
          <body pos="-0.2 0.2 0">
            <joint name="ankle_2" axis="1 1 0" pos="0 0 0" range="-70 -30"/>
            <geom name="right_ankle_geom" fromto="0 0 0 -0.4 0.4 0"/>
          </body>
        </body>
      </body>

      <!-- back leg (-x -y): ankle about (-1 1 0), -70 to -30 -->
      <body name="back_leg">
        <geom name="aux_3_geom" fromto="0 0 0 -0.2 -0.2 0"/>
        <body name="aux_3" pos="-0.2 -0.2 0">
          <joint name="hip_3" axis="0 0 1" pos="0 0 0" range="-30 30"/>
          <geom name="back_leg_geom" fromto="0 0 0 -0.2 -0.2 0"/>
          <body pos="-0.2 -0.2 0">
            <joint name="ankle_3" axis="-1 1 0" pos="0 0 0" range="-70 -30"/>
            <geom name="third_ankle_geom" fromto="0 0 0 -0.4 -0.4 0"/>
          </body>
        </body>
      </body>

      <!-- right back leg (+x -y): ankle about (1 1 0), 30 to 70 -->
      <body name="right_back_leg">
        <geom name="aux_4_geom" fromto="0 0 0 0.2 -0.2 0"/>
        <body name="aux_4" pos="0.2 -0.2 0">
          <joint name="hip_4" axis="0 0 1" pos="0 0 0" range="-30 30"/>
          <geom name="rightback_leg_geom" fromto="0 0 0 0.2 -0.2 0"/>
          <body pos="0.2 -0.2 0">
            <joint name="ankle_4" axis="1 1 0" pos="0 0 0" range="30 70"/>
            <geom name="fourth_ankle_geom" fromto="0 0 0 0.4 -0.4 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- as published: the right back leg first, then front left, front right, back -->
    <motor joint="hip_4"/>
    <motor joint="ankle_4"/>
    <motor joint="hip_1"/>
    <motor joint="ankle_1"/>
    <motor joint="hip_2"/>
    <motor joint="ankle_2"/>
    <motor joint="hip_3"/>
    <motor joint="ankle_3"/>
  </actuator>
</mujoco>
