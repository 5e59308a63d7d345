<!--
  InvertedDoublePendulum: a cart on a rail carrying two poles in series, to be balanced
  upright. Used by the project's InvertedDoublePendulum-v4 task (crates/envs).

  Every physics number below is the value of Gymnasium 0.29.1's
  inverted_double_pendulum.xml (MIT licence), so that this model compiles to a
  bit-identical MjModel; tests/golden/check_models.py proves it. Layout and comments are
  this project's.

  Compiled sizes: nq 3, nv 3, nu 1, nbody 4 (world included), one site (the tip of the
  second pole, whose position the reward reads).
  qpos order: slider (cart x), hinge (first pole), hinge2 (second pole, relative to the
  first); qpos0 = [0, 0, 0]. No geom collides (contype 0 everywhere); the only
  constraint is the slider's limit.
-->
<mujoco model="cartpole">
  <!-- Masses and inertias from the geoms. -->
  <compiler inertiafromgeom="true"/>

  <!-- RK4 at 10 ms; the env repeats each action 5 times (dt 0.05). Gravity has a tiny
       x component (1e-5), as in the reference. -->
  <option timestep="0.01" integrator="RK4" gravity="1e-5 0 -9.81"/>

  <size nstack="3000"/>

  <!-- Unused by the env (its frame_skip is 5), kept from the reference. -->
  <custom>
    <numeric name="frame_skip" data="2"/>
  </custom>

  <default>
    <joint damping="0.05"/>
    <geom contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>

  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -3.0" size="40 40 40" rgba="0.8 0.9 0.8 1"/>
    <geom name="rail" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <!-- Cart travel ±1 m, with a 1 cm limit margin. -->
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" limited="true" range="-1 1" margin="0.01"/>
      <geom name="cart" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>
      <!-- Two 0.6 m poles; their hinges are unlimited. -->
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0 0 0.6" size="0.045 0.3" rgba="0 0.7 0.7 1"/>
        <body name="pole2" pos="0 0 0.6">
          <joint name="hinge2" type="hinge" axis="0 1 0" pos="0 0 0"/>
          <geom name="cpole2" type="capsule" fromto="0 0 0 0 0 0.6" size="0.045 0.3" rgba="0 0.7 0.7 1"/>
          <!-- The tip: at rest 1.2 m above the rail. -->
          <site name="tip" pos="0 0 .6" size="0.01 0.01"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- A force on the cart, gear 500, controls in [-1, 1]. -->
  <actuator>
    <motor name="slide" joint="slider" gear="500" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
