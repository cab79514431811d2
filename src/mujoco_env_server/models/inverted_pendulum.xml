<!--
  inverted_pendulum: a cart on a rail along x with a pole hinged on it; the task is to keep the
  pole upright.

  Reproduces the Gym InvertedPendulum-v2 benchmark model (gym 0.19,
  envs/mujoco/assets/inverted_pendulum.xml, OpenAI, MIT): the same bodies, joints, geoms and
  actuator, in the same order, with the published numbers. test/test_model_conformance.cpp
  proves that both compile to the same mjModel and simulate bit for bit alike; only the
  colours differ.

  Units: SI (m, kg, s, N); joint ranges in degrees (compiler angle="degree").
  Coordinates: local: each position is relative to the parent body's frame. x along the rail,
  z up; the pole turns about y. No floor; nothing collides (contype 0 everywhere).
  Masses and inertias come from the capsules (density 1000). RK4 at 20 ms.

  qpos = qvel: slider (cart position, m, limited to [-1, 1]), hinge (pole angle, limited to
  +-90 degrees). ctrl: one force on the cart, in [-3, 3], gear 100 (N).
-->
<mujoco model="inverted pendulum">
  <compiler inertiafromgeom="true" angle="degree" coordinate="local"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <size nstack="3000"/>

  <default>
    <!-- limited joints, damped, no armature -->
    <joint limited="true" armature="0" damping="1"/>
    <!-- capsules that never collide -->
    <geom type="capsule" contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>

  <worldbody>
    <!-- rail: a 2 m capsule along x (turned 90 degrees about y), fixed to the world -->
    <geom name="rail" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1" rgba="0.3 0.3 0.7 1"/>

    <!-- cart: slides along x on the rail -->
    <body name="cart">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" range="-1 1"/>
      <geom name="cart" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>

      <!-- pole: hinge about y at the cart; a 0.6 m capsule, leaning 1 mm to +x -->
      <body name="pole">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" range="-90 90"/>
        <geom name="cpole" fromto="0 0 0 0.001 0 0.6" size="0.049 0.3" rgba="0 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- the force on the cart -->
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
