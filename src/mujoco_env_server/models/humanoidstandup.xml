<!--
  humanoidstandup: the humanoid of humanoid.xml lying on its back on the floor, that learns to
  stand up.

  Reproduces the Gym HumanoidStandup-v2 benchmark model (gym 0.19,
  envs/mujoco/assets/humanoidstandup.xml, OpenAI, MIT): the same bodies, joints, geoms, tendons
  and actuators, in the same order, with the published numbers. test/test_model_conformance.cpp
  proves that both compile to the same mjModel and simulate bit for bit alike; only the look
  (textures, colours, light) differs.

  It is humanoid.xml with the body laid out along +x instead of -z (torso 10.5 cm up, head at
  -x, legs towards +x, feet turned down 10 cm) and one range changed: left_hip_y reaches -120
  degrees (-110 on the right, and in humanoid.xml). Everything else, physics included, is equal.

  Units: SI (m, kg, s, N, N m); joint ranges in degrees (compiler angle="degree").
  Coordinates: local: each position is relative to the parent body's frame. z up; lying, the
  robot's head points to -x. Masses and inertias come from the geoms (density 1000).
  Solver: PGS, 50 iterations, RK4 at 3 ms.

  qpos, qvel and ctrl: the layouts of humanoid.xml.
-->
<mujoco model="humanoidstandup">
  <compiler inertiafromgeom="true" angle="degree"/>
  <option timestep="0.003" integrator="RK4" solver="PGS" iterations="50"/>
  <!-- nkey: five blank keyframes; nuser_geom: one user number per geom (the head's is 258) -->
  <size nuser_geom="1" nkey="5"/>

  <default>
    <!-- contacts everywhere (the robot touches itself too): 1 mm margin, condim 1 -->
    <geom contype="1" conaffinity="1" condim="1" margin="0.001"/>
    <motor ctrllimited="true" ctrlrange="-0.4 0.4"/>

    <!-- the robot: capsules; limited hinges, by default with unit armature and damping -->
    <default class="humanoid">
      <joint type="hinge" limited="true" armature="1" damping="1"/>
      <geom type="capsule" rgba="0.8 0.6 0.4 1"/>

      <!-- root: unlimited, no armature, damping or spring -->
      <default class="root">
        <joint limited="false" armature="0" damping="0" stiffness="0"/>
      </default>
      <!-- abdomen and hips: stiff, well damped -->
      <default class="abdomen">
        <joint armature="0.02" damping="5"/>
      </default>
      <default class="hip">
        <joint pos="0 0 0" armature="0.01" damping="5" stiffness="10"/>
      </default>
      <!-- knees: about -y, 2 cm above the shin's top, -160 to -2 degrees -->
      <default class="knee">
        <joint axis="0 -1 0" pos="0 0 0.02" range="-160 -2" armature="0.0060"/>
      </default>
      <!-- shoulders: a weak spring; elbows: none -->
      <default class="shoulder">
        <joint pos="0 0 0" stiffness="1"/>
      </default>
      <default class="elbow">
        <joint pos="0 0 0" range="-90 50" armature="0.0028" stiffness="0"/>
      </default>
    </default>
  </default>

  <visual>
    <map fogstart="3" fogend="5"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" width="100" height="100" rgb1="0.4 0.5 0.6" rgb2="0 0 0"/>
    <texture name="grid" type="2d" builtin="checker" width="100" height="100" rgb1="0 0 0" rgb2="0.8 0.8 0.8"/>
    <material name="grid" texture="grid" texrepeat="60 60" specular="1" shininess="1" reflectance="0.5"/>
  </asset>

  <worldbody>
    <light directional="true" pos="0 0 1.3" dir="0 0 -1" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <!-- floor: z = 0, full friction cone (condim 3) -->
    <geom name="floor" type="plane" size="20 20 0.125" condim="3" friction="1 0.1 0.1" material="grid"/>

    <!-- torso: on its back, 10.5 cm up, free in space; chest, head (at -x), upper waist (at +x) -->
    <body name="torso" childclass="humanoid" pos="0 0 0.105">
      <camera name="track" mode="trackcom" xyaxes="1 0 0 0 0 1" pos="0 -3 0.5"/>
      <joint name="root" class="root" type="free" pos="0 0 0"/>
      <geom name="torso1" fromto="0 -0.07 0 0 0.07 0" size="0.07"/>
      <geom name="head" type="sphere" pos="-0.15 0 0" size="0.09" user="258"/>
      <geom name="uwaist" fromto="0.11 -0.06 0 0.11 0.06 0" size="0.06"/>

      <!-- lower waist: hinges about z, then y, 6.5 cm above it -->
      <body name="lwaist" pos="0.21 0 0" quat="1 0 -0.002 0">
        <geom name="lwaist" fromto="0 -0.06 0 0 0.06 0" size="0.06"/>
        <joint name="abdomen_z" class="abdomen" axis="0 0 1" pos="0 0 0.065" range="-45 45" stiffness="20"/>
        <joint name="abdomen_y" class="abdomen" axis="0 1 0" pos="0 0 0.065" range="-75 30" stiffness="10"/>

        <!-- pelvis: hinge about x, 10 cm above it -->
        <body name="pelvis" pos="0.165 0 0" quat="1 0 -0.002 0">
          <joint name="abdomen_x" class="abdomen" axis="1 0 0" pos="0 0 0.1" range="-35 35" stiffness="10"/>
          <geom name="butt" fromto="-0.02 -0.07 0 -0.02 0.07 0" size="0.09"/>

          <!-- right thigh: hip hinges about x, z, y -->
          <body name="right_thigh" pos="0 -0.1 0">
            <joint name="right_hip_x" class="hip" axis="1 0 0" range="-25 5"/>
            <joint name="right_hip_z" class="hip" axis="0 0 1" range="-60 35"/>
            <joint name="right_hip_y" class="hip" axis="0 1 0" range="-110 20" armature="0.0080" stiffness="20"/>
            <geom name="right_thigh1" fromto="0 0 0 0.34 0.01 0" size="0.06"/>
            <!-- right shin: knee -->
            <body name="right_shin" pos="0.403 0.01 0">
              <joint name="right_knee" class="knee"/>
              <geom name="right_shin1" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <!-- right foot: a ball, no joint, turned down to the floor -->
              <body name="right_foot" pos="0.35 0 -0.10">
                <geom name="right_foot" type="sphere" pos="0 0 0.1" size="0.075" user="0"/>
              </body>
            </body>
          </body>

          <!-- left thigh: the mirror image (hip x and z axes reversed); hip_y reaches -120 -->
          <body name="left_thigh" pos="0 0.1 0">
            <joint name="left_hip_x" class="hip" axis="-1 0 0" range="-25 5"/>
            <joint name="left_hip_z" class="hip" axis="0 0 -1" range="-60 35"/>
            <joint name="left_hip_y" class="hip" axis="0 1 0" range="-120 20" stiffness="20"/>
            <geom name="left_thigh1" fromto="0 0 0 0.34 -0.01 0" size="0.06"/>
            <!-- left shin: knee, with a weak spring (the right one has none) -->
            <body name="left_shin" pos="0.403 -0.01 0">
              <joint name="left_knee" class="knee" stiffness="1"/>
              <geom name="left_shin1" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <body name="left_foot" pos="0.35 0 -0.1">
                <geom name="left_foot" type="sphere" pos="0 0 0.1" size="0.075" user="0"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm: two shoulder hinges about oblique axes, an elbow, a ball hand -->
      <body name="right_upper_arm" pos="0 -0.17 0.06">
        <joint name="right_shoulder1" class="shoulder" axis="2 1 1" range="-85 60" armature="0.0068"/>
        <joint name="right_shoulder2" class="shoulder" axis="0 -1 1" range="-85 60" armature="0.0051"/>
        <geom name="right_uarm1" fromto="0 0 0 0.16 -0.16 -0.16" size="0.04 0.16"/>
        <body name="right_lower_arm" pos="0.18 -0.18 -0.18">
          <joint name="right_elbow" class="elbow" axis="0 -1 1"/>
          <geom name="right_larm" fromto="0.01 0.01 0.01 0.17 0.17 0.17" size="0.031"/>
          <geom name="right_hand" type="sphere" pos="0.18 0.18 0.18" size="0.04"/>
          <camera mode="fixed" pos="0 0 0"/>
        </body>
      </body>

      <!-- left arm: the mirror image -->
      <body name="left_upper_arm" pos="0 0.17 0.06">
        <joint name="left_shoulder1" class="shoulder" axis="2 -1 1" range="-60 85" armature="0.0068"/>
        <joint name="left_shoulder2" class="shoulder" axis="0 1 1" range="-60 85" armature="0.0051"/>
        <geom name="left_uarm1" fromto="0 0 0 0.16 0.16 -0.16" size="0.04 0.16"/>
        <body name="left_lower_arm" pos="0.18 0.18 -0.18">
          <joint name="left_elbow" class="elbow" axis="0 -1 -1"/>
          <geom name="left_larm" fromto="0.01 -0.01 0.01 0.17 -0.17 0.17" size="0.031"/>
          <geom name="left_hand" type="sphere" pos="0.18 -0.18 0.18" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- hip-knee couplings, length = knee - hip_y (no spring, no limit) -->
    <fixed name="left_hipknee" limited="false">
      <joint joint="left_hip_y" coef="-1"/>
      <joint joint="left_knee" coef="1"/>
    </fixed>
    <fixed name="right_hipknee" limited="false">
      <joint joint="right_hip_y" coef="-1"/>
      <joint joint="right_knee" coef="1"/>
    </fixed>
  </tendon>

  <actuator>
    <!-- abdomen -->
    <motor name="abdomen_y" joint="abdomen_y" gear="100"/>
    <motor name="abdomen_z" joint="abdomen_z" gear="100"/>
    <motor name="abdomen_x" joint="abdomen_x" gear="100"/>
    <!-- right leg, left leg -->
    <motor name="right_hip_x" joint="right_hip_x" gear="100"/>
    <motor name="right_hip_z" joint="right_hip_z" gear="100"/>
    <motor name="right_hip_y" joint="right_hip_y" gear="300"/>
    <motor name="right_knee" joint="right_knee" gear="200"/>
    <motor name="left_hip_x" joint="left_hip_x" gear="100"/>
    <motor name="left_hip_z" joint="left_hip_z" gear="100"/>
    <motor name="left_hip_y" joint="left_hip_y" gear="300"/>
    <motor name="left_knee" joint="left_knee" gear="200"/>
    <!-- right arm, left arm -->
    <motor name="right_shoulder1" joint="right_shoulder1" gear="25"/>
    <motor name="right_shoulder2" joint="right_shoulder2" gear="25"/>
    <motor name="right_elbow" joint="right_elbow" gear="25"/>
    <motor name="left_shoulder1" joint="left_shoulder1" gear="25"/>
    <motor name="left_shoulder2" joint="left_shoulder2" gear="25"/>
    <motor name="left_elbow" joint="left_elbow" gear="25"/>
  </actuator>
</mujoco>
