<!--
  InvertedPendulum: a cart on a 2 m rail with a pole hinged on it, to be kept upright.
  Used by the project's InvertedPendulum-v4 task (crates/envs).

  Every physics number below is the value of Gymnasium 0.29.1's inverted_pendulum.xml
  (MIT licence), so that this model compiles to a bit-identical MjModel;
  tests/golden/check_models.py proves it. Layout and comments are this project's.

  Compiled sizes: nq 2, nv 2, nu 1, nbody 3 (world included).
  qpos order: slider (cart x, m), hinge (pole angle, rad); qpos0 = [0, 0].
  No geom collides (contype 0 everywhere), so the only constraints are the joint limits.
-->
<mujoco model="inverted pendulum">
  <!-- Joint ranges in degrees (the default); masses and inertias from the geoms. -->
  <compiler inertiafromgeom="true"/>

  <!-- RK4 at 20 ms; the env repeats each action twice (dt 0.04). -->
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>

  <size nstack="3000"/>

  <default>
    <!-- Both joints: no armature, damping 1, limited. -->
    <joint armature="0" damping="1" limited="true"/>
    <geom contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
    <tendon/>
    <motor ctrlrange="-3 3"/>
  </default>

  <worldbody>
    <!-- The rail: a thin capsule along x (rotated 90 degrees about y), rendering only. -->
    <geom name="rail" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" range="-1 1" limited="true"/>
      <geom name="cart" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>
      <!-- The pole: 0.6 m, leaning 1 mm along x at its top, so upright is not an exact
           equilibrium. Hinge limits ±90 degrees. -->
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" range="-90 90"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049 0.3" rgba="0 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>

  <!-- A force on the cart, gear 100, controls in [-3, 3]. -->
  <actuator>
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
