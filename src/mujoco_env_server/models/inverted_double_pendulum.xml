<!--
  inverted_double_pendulum: a cart on a rail along x carrying two poles in a chain; the task is
  to keep the tip of the upper pole high.

  Reproduces the Gym InvertedDoublePendulum-v2 benchmark model (gym 0.19,
  envs/mujoco/assets/inverted_double_pendulum.xml, OpenAI, MIT): the same bodies, joints, geoms,
  site and actuator, in the same order, with the published numbers.
  test/test_model_conformance.cpp proves that both compile to the same mjModel and simulate bit
  for bit alike; only the colours differ. Gym's <custom> frame_skip is left out: the env fixes
  frame_skip = 5 itself.

  Units: SI (m, kg, s, N). Coordinates: local: each position is relative to the parent body's
  frame. x along the rail, z up; the poles turn about y. Gravity has a tiny x part (1e-5), as
  published, which breaks the symmetry of the upright pose. A floor 3 m below is drawn but
  nothing collides (contype 0 everywhere). Masses and inertias come from the capsules
  (density 1000). RK4 at 10 ms.

  qpos = qvel: slider (cart position, m, limited to [-1, 1]), hinge, hinge2 (pole angles, rad,
  unlimited). ctrl: one force on the cart, in [-1, 1], gear 500 (N).
  Site "tip": the top of the upper pole (the reward reads its height).
-->
<mujoco model="cartpole">
  <compiler inertiafromgeom="true" coordinate="local"/>
  <option timestep="0.01" integrator="RK4" gravity="1e-5 0 -9.81"/>
  <size nstack="3000"/>

  <default>
    <!-- lightly damped joints, unlimited unless said otherwise -->
    <joint limited="false" damping="0.05"/>
    <!-- capsules that never collide -->
    <geom type="capsule" contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>

  <worldbody>
    <!-- floor (visual only: contype 0) and rail, a 2 m capsule along x -->
    <geom name="floor" type="plane" pos="0 0 -3.0" size="40 40 40" rgba="0.8 0.9 0.8 1"/>
    <geom name="rail" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1" rgba="0.3 0.3 0.7 1"/>

    <!-- cart: slides along x, limited with a 1 cm margin -->
    <body name="cart">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" limited="true" range="-1 1" margin="0.01"/>
      <geom name="cart" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>

      <!-- lower pole: hinge about y at the cart, 0.6 m long -->
      <body name="pole">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0"/>
        <geom name="cpole" fromto="0 0 0 0 0 0.6" size="0.045 0.3" rgba="0 0.7 0.7 1"/>

        <!-- upper pole: hinge about y at the lower pole's top, 0.6 m long, tip site on top -->
        <body name="pole2" pos="0 0 0.6">
          <joint name="hinge2" type="hinge" axis="0 1 0" pos="0 0 0"/>
          <geom name="cpole2" fromto="0 0 0 0 0 0.6" size="0.045 0.3" rgba="0 0.7 0.7 1"/>
          <site name="tip" pos="0 0 0.6" size="0.01 0.01"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- the force on the cart -->
    <motor name="slide" joint="slider" gear="500" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
