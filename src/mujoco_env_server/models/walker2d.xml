<!--
  walker2d: a planar biped (torso and two legs of thigh, leg and foot) that learns to walk forward.

  Reproduces the Gym Walker2d-v3 benchmark model (gym 0.19, envs/mujoco/assets/walker2d.xml,
  OpenAI, MIT): the same bodies, joints, geoms and actuators, in the same order, with the
  published numbers. test/test_model_conformance.cpp proves that both compile to the same
  mjModel and simulate bit for bit alike; only the look (textures, colours, light) differs.

  Units: SI (m, kg, s, N, N m); joint ranges in degrees (compiler angle="degree").
  Coordinates: GLOBAL (coordinate="global", as published): every body, joint, geom and camera
  position below is in the world frame of the initial pose, not relative to the parent body.
  x points forward, z up; the model moves in the x-z plane, its hinges turn about y.
  Masses and inertias come from the capsules (density 1000, inertiafromgeom).

  qpos = qvel: rootx, rootz (height, qpos0 = 1.25), rooty, then thigh, leg, foot of the right
  leg, then of the left leg. ctrl: the six leg motors in that order, each in [-1, 1], gear 100.
  The two legs are alike but for the left foot's friction (1.9 against 0.9).
-->
<mujoco model="walker2d">
  <compiler inertiafromgeom="true" angle="degree" coordinate="global"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <!-- contacts: the floor touches the robot, the robot does not touch itself (conaffinity 0) -->
    <geom contype="1" conaffinity="0" condim="3" density="1000" friction="0.7 0.1 0.1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>

    <!-- the robot: capsules (friction 0.9, the rest of friction as above); hinges about -y -->
    <default class="walker">
      <joint type="hinge" axis="0 -1 0" limited="true" armature="0.01" damping="0.1"/>
      <geom type="capsule" friction="0.9" rgba="0.8 0.6 0.4 1"/>

      <!-- root dofs: unlimited, no armature, damping or spring -->
      <default class="root">
        <joint limited="false" armature="0" damping="0" stiffness="0"/>
      </default>
      <!-- the left leg, coloured apart -->
      <default class="left">
        <geom rgba="0.7 0.3 0.6 1"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" width="100" height="100" rgb1="0.4 0.5 0.6" rgb2="0 0 0"/>
    <texture name="grid" type="2d" builtin="checker" width="100" height="100" rgb1="0 0 0" rgb2="0.8 0.8 0.8"/>
    <material name="grid" texture="grid" texrepeat="60 60" specular="1" shininess="1" reflectance="0.5"/>
  </asset>

  <worldbody>
    <light directional="true" pos="0 0 1.3" dir="0 0 -1" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <!-- floor: z = 0; touches the robot (conaffinity 1) -->
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1" condim="3" material="grid"/>

    <!-- torso: upright capsule from z 1.05 to 1.45 -->
    <body name="torso" childclass="walker" pos="0 0 1.25">
      <camera name="track" mode="trackcom" xyaxes="1 0 0 0 0 1" pos="0 -3 1"/>
      <!-- root: slide along x, slide along z (ref 1.25, so qpos[1] is the height), hinge about y -->
      <joint name="rootx" class="root" type="slide" axis="1 0 0" pos="0 0 0"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1" pos="0 0 0" ref="1.25"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0" pos="0 0 1.25"/>
      <geom name="torso_geom" fromto="0 0 1.45 0 0 1.05" size="0.05"/>

      <!-- right thigh: hinge about -y at the hip (z 1.05), 0 to 150 degrees -->
      <body name="thigh" pos="0 0 1.05">
        <joint name="thigh_joint" pos="0 0 1.05" range="-150 0"/>
        <geom name="thigh_geom" fromto="0 0 1.05 0 0 0.6" size="0.05"/>
        <!-- right leg: hinge at the knee (z 0.6), 0 to 150 degrees -->
        <body name="leg" pos="0 0 0.35">
          <joint name="leg_joint" pos="0 0 0.6" range="-150 0"/>
          <geom name="leg_geom" fromto="0 0 0.6 0 0 0.1" size="0.04"/>
          <!-- right foot: hinge at the ankle (z 0.1), +-45 degrees; a capsule forward of it -->
          <body name="foot" pos="0.2 0 0">
            <joint name="foot_joint" pos="0 0 0.1" range="-45 45"/>
            <geom name="foot_geom" fromto="-0.0 0 0.1 0.2 0 0.1" size="0.06"/>
          </body>
        </body>
      </body>

      <!-- left thigh, leg, foot: the right leg again, but for the foot's friction -->
      <body name="thigh_left" childclass="left" pos="0 0 1.05">
        <joint name="thigh_left_joint" pos="0 0 1.05" range="-150 0"/>
        <geom name="thigh_left_geom" fromto="0 0 1.05 0 0 0.6" size="0.05"/>
        <body name="leg_left" pos="0 0 0.35">
          <joint name="leg_left_joint" pos="0 0 0.6" range="-150 0"/>
          <geom name="leg_left_geom" fromto="0 0 0.6 0 0 0.1" size="0.04"/>
          <body name="foot_left" pos="0.2 0 0">
            <joint name="foot_left_joint" pos="0 0 0.1" range="-45 45"/>
            <geom name="foot_left_geom" fromto="-0.0 0 0.1 0.2 0 0.1" size="0.06" friction="1.9"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- right hip, knee, ankle, then left hip, knee, ankle -->
    <motor joint="thigh_joint" gear="100"/>
    <motor joint="leg_joint" gear="100"/>
    <motor joint="foot_joint" gear="100"/>
    <motor joint="thigh_left_joint" gear="100"/>
    <motor joint="leg_left_joint" gear="100"/>
    <motor joint="foot_left_joint" gear="100"/>
  </actuator>
</mujoco>
