<!--
  hopper: a planar one-legged robot (torso, thigh, leg, foot) that learns to hop forward.

  Reproduces the Gym Hopper-v3 benchmark model (gym 0.19, envs/mujoco/assets/hopper.xml,
  OpenAI, MIT): the same bodies, joints, geoms and actuators, in the same order, with the
  published numbers. test/test_model_conformance.cpp proves that both compile to the same
  mjModel and simulate bit for bit alike; only the look (textures, colours, light) differs.

  Units: SI (m, kg, s, N, N m); joint ranges in degrees (compiler angle="degree").
  Coordinates: GLOBAL (coordinate="global", as published): every body, joint, geom and camera
  position below is in the world frame of the initial pose, not relative to the parent body.
  x points forward, z up; the model moves in the x-z plane, its hinges turn about y.
  Masses and inertias come from the capsules (density 1000, inertiafromgeom).

  qpos = qvel: rootx, rootz (height, qpos0 = 1.25), rooty, thigh_joint, leg_joint, foot_joint.
  ctrl: thigh, leg, foot motors, each in [-1, 1], times a gear of 200 (N m).
-->
<mujoco model="hopper">
  <compiler inertiafromgeom="true" angle="degree" coordinate="global"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <!-- contacts everywhere: soft, 1 mm margin, no tangential friction cone (condim 1) -->
    <geom contype="1" conaffinity="1" condim="1" margin="0.001" solref="0.02 1" solimp="0.8 0.8 0.01"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>

    <!-- the robot: capsules; hinges about -y, with unit armature and damping, limited -->
    <default class="hopper">
      <joint type="hinge" axis="0 -1 0" limited="true" armature="1" damping="1"/>
      <geom type="capsule" friction="0.9" rgba="0.8 0.6 0.4 1"/>

      <!-- root dofs: unlimited, no armature, damping or spring -->
      <default class="root">
        <joint limited="false" armature="0" damping="0" stiffness="0"/>
      </default>
    </default>
  </default>

  <visual>
    <map znear="0.02" zfar="50"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" width="100" height="100" rgb1="0.4 0.5 0.6" rgb2="0 0 0"/>
    <texture name="grid" type="2d" builtin="checker" width="100" height="100" rgb1="0 0 0" rgb2="0.8 0.8 0.8"/>
    <material name="grid" texture="grid" texrepeat="60 60" specular="1" shininess="1" reflectance="0.5"/>
  </asset>

  <worldbody>
    <light directional="true" pos="0 0 1.3" dir="0 0 -1" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <!-- floor: z = 0, full friction cone (condim 3) -->
    <geom name="floor" type="plane" size="20 20 0.125" condim="3" material="grid"/>

    <!-- torso: upright capsule from z 1.05 to 1.45 -->
    <body name="torso" childclass="hopper" pos="0 0 1.25">
      <camera name="track" mode="trackcom" xyaxes="1 0 0 0 0 1" pos="0 -3 1"/>
      <!-- root: slide along x, slide along z (ref 1.25, so qpos[1] is the height), hinge about y -->
      <joint name="rootx" class="root" type="slide" axis="1 0 0" pos="0 0 0"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1" pos="0 0 0" ref="1.25"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0" pos="0 0 1.25"/>
      <geom name="torso_geom" fromto="0 0 1.45 0 0 1.05" size="0.05"/>

      <!-- thigh: hinge about -y at the hip (z 1.05), 0 to 150 degrees -->
      <body name="thigh" pos="0 0 1.05">
        <joint name="thigh_joint" pos="0 0 1.05" range="-150 0"/>
        <geom name="thigh_geom" fromto="0 0 1.05 0 0 0.6" size="0.05"/>

        <!-- leg: hinge about -y at the knee (z 0.6), 0 to 150 degrees -->
        <body name="leg" pos="0 0 0.35">
          <joint name="leg_joint" pos="0 0 0.6" range="-150 0"/>
          <geom name="leg_geom" fromto="0 0 0.6 0 0 0.1" size="0.04"/>

          <!-- foot: hinge about -y at the ankle (z 0.1), +-45 degrees; grippy (friction 2) -->
          <body name="foot" pos="0.13 0 0">
            <joint name="foot_joint" pos="0 0 0.1" range="-45 45"/>
            <geom name="foot_geom" fromto="-0.13 0 0.1 0.26 0 0.1" size="0.06" friction="2"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- hip, knee, ankle torques -->
    <motor joint="thigh_joint" gear="200"/>
    <motor joint="leg_joint" gear="200"/>
    <motor joint="foot_joint" gear="200"/>
  </actuator>
</mujoco>
