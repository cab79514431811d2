<!--
  wheeled_cart: a planar two-wheeled cart with a mast, written for this project as the example
  robot of a task file (wheeled_cart.yaml, docs/task_files.md). It drives along x on a flat floor;
  each wheel has a torque motor. Driving hard tips it onto its back wheel (the mast raises the mass
  centre), and a pitch beyond the task file's angle range ends the episode.

  qpos = qvel: rootx, rootz (height of the chassis centre, qpos0 = 0.12), rooty (pitch),
  front_axle, rear_axle.  Actions: the two wheel torques in [-1, 1] (gear 1.5 N m).
-->
<mujoco model="wheeled_cart">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.005" integrator="Euler"/>
  <default>
    <joint limited="false" damping="0" armature="0"/>
    <geom contype="1" conaffinity="1" condim="3" friction="1 0.1 0.1" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="1.5"/>
    <default class="wheel">
      <joint type="hinge" axis="0 1 0" damping="0.08" armature="0.002"/>
      <geom type="cylinder" size="0.1 0.025" euler="1.5707963267948966 0 0" density="500" rgba="0.2 0.2 0.2 1"/>
    </default>
  </default>
  <worldbody>
    <light cutoff="100" diffuse="1 1 1" dir="0 0 -1.3" directional="true" pos="0 0 1.3" specular=".1 .1 .1"/>
    <geom name="floor" type="plane" pos="0 0 0" size="100 2 0.1" rgba="0.4 0.5 0.6 1"/>
    <body name="chassis" pos="0 0 0.12">
      <camera name="track" mode="trackcom" pos="0 -2 0.3" xyaxes="1 0 0 0 0 1"/>
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 0"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 0" ref="0.12"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0"/>
      <geom name="chassis_geom" type="box" size="0.25 0.08 0.03" density="1000"/>
      <geom name="mast_geom" type="capsule" fromto="0 0 0.03 0 0 0.4" size="0.025" density="1000"/>
      <geom name="head_geom" type="sphere" pos="0 0 0.42" size="0.05" density="2000" rgba="0.9 0.3 0.2 1"/>
      <body name="front_wheel" pos="0.2 0 -0.02">
        <joint name="front_axle" class="wheel"/>
        <geom name="front_wheel_geom" class="wheel"/>
      </body>
      <body name="rear_wheel" pos="-0.2 0 -0.02">
        <joint name="rear_axle" class="wheel"/>
        <geom name="rear_wheel_geom" class="wheel"/>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="chassis" body2="front_wheel"/>
    <exclude body1="chassis" body2="rear_wheel"/>
  </contact>
  <actuator>
    <motor name="front_motor" joint="front_axle"/>
    <motor name="rear_motor" joint="rear_axle"/>
  </actuator>
</mujoco>
