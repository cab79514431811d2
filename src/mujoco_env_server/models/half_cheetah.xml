<!--
  half_cheetah: a planar two-legged "cheetah" (torso with head, back and front legs of thigh,
  shin and foot) that learns to run forward.

  Reproduces the Gym HalfCheetah-v3 benchmark model (gym 0.19,
  envs/mujoco/assets/half_cheetah.xml, OpenAI, MIT): the same bodies, joints, geoms and
  actuators, in the same order, with the published numbers. test/test_model_conformance.cpp
  proves that both compile to the same mjModel and simulate bit for bit alike; only the look
  (textures, colours, light) differs.

  Units: SI (m, kg, s, N, N m); ANGLES IN RADIANS (compiler angle="radian"), both the joint
  ranges and the axisangle of the limb capsules.
  Coordinates: local: each position is relative to the parent body's frame. x points forward,
  z up; the model moves in the x-z plane, every hinge turns about +y.
  Masses come from the capsules' volumes, scaled so that the whole robot weighs 14 kg
  (settotalmass); each leg hinge has its own spring (stiffness) and damper.

  qpos = qvel: rootx, rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot.
  ctrl: the six leg motors in that order, each in [-1, 1], gears 120 90 60 120 60 30 (N m).
-->
<mujoco model="cheetah">
  <compiler inertiafromgeom="true" angle="radian" coordinate="local" settotalmass="14"/>
  <option timestep="0.01" gravity="0 0 -9.81"/>
  <size nuser_geom="1" nstack="300000"/>

  <default>
    <!-- contacts: the floor touches the robot, the robot does not touch itself (conaffinity 0) -->
    <geom contype="1" conaffinity="0" condim="3" friction="0.4 0.1 0.1" solref="0.02 1" solimp="0.0 0.8 0.01"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>

    <!-- the robot: capsules; limited hinges about +y with soft limits, a default spring of 8 -->
    <default class="cheetah">
      <joint type="hinge" axis="0 1 0" pos="0 0 0" limited="true" armature="0.1" damping="0.01" stiffness="8" solreflimit="0.02 1" solimplimit="0 0.8 0.03"/>
      <geom type="capsule" rgba="0.8 0.6 0.4 1"/>

      <!-- root dofs: unlimited, no armature, damping or spring -->
      <default class="root">
        <joint limited="false" armature="0" damping="0" stiffness="0"/>
      </default>
      <!-- shins and feet, coloured apart -->
      <default class="lower">
        <geom rgba="0.9 0.6 0.6 1"/>
      </default>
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

    <!-- torso: a 1 m capsule along x, 0.7 m up, with the head forward and up -->
    <body name="torso" childclass="cheetah" pos="0 0 0.7">
      <camera name="track" mode="trackcom" xyaxes="1 0 0 0 0 1" pos="0 -3 0.3"/>
      <!-- root: slide along x, slide along z, hinge about y -->
      <joint name="rootx" class="root" type="slide" axis="1 0 0"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0"/>
      <geom name="torso" fromto="-0.5 0 0 0.5 0 0" size="0.046"/>
      <geom name="head" pos="0.6 0 0.1" axisangle="0 1 0 0.87" size="0.046 0.15"/>

      <!-- back thigh: hinge at the torso's rear end, -0.52 to 1.05 rad -->
      <body name="bthigh" pos="-0.5 0 0">
        <joint name="bthigh" range="-0.52 1.05" stiffness="240" damping="6"/>
        <geom name="bthigh" pos="0.1 0 -0.13" axisangle="0 1 0 -3.8" size="0.046 0.145"/>
        <!-- back shin: hinge at the knee, +-0.785 rad -->
        <body name="bshin" pos="0.16 0 -0.25">
          <joint name="bshin" range="-0.785 0.785" stiffness="180" damping="4.5"/>
          <geom name="bshin" class="lower" pos="-0.14 0 -0.07" axisangle="0 1 0 -2.03" size="0.046 0.15"/>
          <!-- back foot: hinge at the ankle, -0.4 to 0.785 rad -->
          <body name="bfoot" pos="-0.28 0 -0.14">
            <joint name="bfoot" range="-0.4 0.785" stiffness="120" damping="3"/>
            <geom name="bfoot" class="lower" pos="0.03 0 -0.097" axisangle="0 1 0 -0.27" size="0.046 0.094"/>
          </body>
        </body>
      </body>

      <!-- front thigh: hinge at the torso's front end, -1 to 0.7 rad -->
      <body name="fthigh" pos="0.5 0 0">
        <joint name="fthigh" range="-1 0.7" stiffness="180" damping="4.5"/>
        <geom name="fthigh" pos="-0.07 0 -0.12" axisangle="0 1 0 0.52" size="0.046 0.133"/>
        <!-- front shin: hinge at the knee, -1.2 to 0.87 rad -->
        <body name="fshin" pos="-0.14 0 -0.24">
          <joint name="fshin" range="-1.2 0.87" stiffness="120" damping="3"/>
          <geom name="fshin" class="lower" pos="0.065 0 -0.09" axisangle="0 1 0 -0.6" size="0.046 0.106"/>
          <!-- front foot: hinge at the ankle, +-0.5 rad -->
          <body name="ffoot" pos="0.13 0 -0.18">
            <joint name="ffoot" range="-0.5 0.5" stiffness="60" damping="1.5"/>
            <geom name="ffoot" class="lower" pos="0.045 0 -0.07" axisangle="0 1 0 -0.6" size="0.046 0.07"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- back hip, knee, ankle, then front hip, knee, ankle -->
    <motor name="bthigh" joint="bthigh" gear="120"/>
    <motor name="bshin" joint="bshin" gear="90"/>
    <motor name="bfoot" joint="bfoot" gear="60"/>
    <motor name="fthigh" joint="fthigh" gear="120"/>
    <motor name="fshin" joint="fshin" gear="60"/>
    <motor name="ffoot" joint="ffoot" gear="30"/>
  </actuator>
</mujoco>
