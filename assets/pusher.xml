<!--
  Pusher: a seven-joint arm (after the PR2's right arm) above a table, a light cylinder
  ("object") to push and a flat disc marking the goal. Used by the project's Pusher-v4
  task (crates/envs).

  Every physics number below is the value of Gymnasium 0.29.1's pusher.xml
  (MIT licence), so that this model compiles to a bit-identical MjModel;
  tests/golden/check_models.py proves it. Layout and comments are this project's.

  Compiled sizes: nq 11, nv 11, nu 7, nbody 13 (world included).
  qpos order: the seven arm hinges (shoulder pan, shoulder lift, upper-arm roll, elbow
  flex, forearm roll, wrist flex, wrist roll), then obj_slidey, obj_slidex,
  goal_slidey, goal_slidex. qpos0 is all zeros. The object's and the goal's slides are
  relative to their body positions (0.45, -0.05), so their qpos are offsets from there.
  Actuator order: the seven arm hinges in joint order.
  Gravity is off. Only the table, the three capsules of the wrist's pusher fork and the
  object's cylinder collide.
-->
<mujoco model="arm3d">
  <!-- Joint ranges in radians; masses and inertias from the geoms (density 300 by
       default, 1e-5 for the object and the goal). -->
  <compiler angle="radian" inertiafromgeom="true"/>

  <!-- Euler at 10 ms, 20 solver iterations, no gravity; the env repeats each action
       5 times (dt 0.05). -->
  <option timestep="0.01" gravity="0 0 0" iterations="20" integrator="Euler"/>

  <default>
    <joint armature="0.04" damping="1" limited="true"/>
    <!-- Geoms collide with nothing unless they say so; normal-only contacts (condim 1)
         with a 2 mm margin. -->
    <geom contype="0" conaffinity="0" condim="1" margin="0.002" friction=".8 .1 .1" density="300"/>
  </default>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" diffuse=".5 .5 .5"/>
    <geom name="table" type="plane" pos="0 0.5 -0.325" size="1 1 0.1" contype="1" conaffinity="1"/>

    <!-- The arm's base, 0.6 m behind the origin, with its two "eyes" (rendering). -->
    <body name="r_shoulder_pan_link" pos="0 -0.6 0">
      <geom name="e1" type="sphere" pos="-0.06 0.05 0.2" size="0.05" rgba="0.6 0.6 0.6 1"/>
      <geom name="e2" type="sphere" pos=" 0.06 0.05 0.2" size="0.05" rgba="0.6 0.6 0.6 1"/>
      <geom name="e1p" type="sphere" pos="-0.06 0.09 0.2" size="0.03" rgba="0.1 0.1 0.1 1"/>
      <geom name="e2p" type="sphere" pos=" 0.06 0.09 0.2" size="0.03" rgba="0.1 0.1 0.1 1"/>
      <geom name="sp" type="capsule" fromto="0 0 -0.4 0 0 0.2" size="0.1"/>
      <joint name="r_shoulder_pan_joint" type="hinge" pos="0 0 0" axis="0 0 1" range="-2.2854 1.714602" damping="1.0"/>

      <body name="r_shoulder_lift_link" pos="0.1 0 0">
        <geom name="sl" type="capsule" fromto="0 -0.1 0 0 0.1 0" size="0.1"/>
        <joint name="r_shoulder_lift_joint" type="hinge" pos="0 0 0" axis="0 1 0" range="-0.5236 1.3963" damping="1.0"/>

        <body name="r_upper_arm_roll_link" pos="0 0 0">
          <geom name="uar" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.02"/>
          <joint name="r_upper_arm_roll_joint" type="hinge" pos="0 0 0" axis="1 0 0" range="-1.5 1.7" damping="0.1"/>

          <!-- The upper arm, 0.4 m along x; no joint of its own. -->
          <body name="r_upper_arm_link" pos="0 0 0">
            <geom name="ua" type="capsule" fromto="0 0 0 0.4 0 0" size="0.06"/>

            <body name="r_elbow_flex_link" pos="0.4 0 0">
              <geom name="ef" type="capsule" fromto="0 -0.02 0 0.0 0.02 0" size="0.06"/>
              <joint name="r_elbow_flex_joint" type="hinge" pos="0 0 0" axis="0 1 0" range="-2.3213 0" damping="0.1"/>

              <body name="r_forearm_roll_link" pos="0 0 0">
                <geom name="fr" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.02"/>
                <joint name="r_forearm_roll_joint" type="hinge" pos="0 0 0" axis="1 0 0" range="-1.5 1.5" damping=".1" limited="true"/>

                <!-- The forearm, 0.291 m along x; no joint of its own. -->
                <body name="r_forearm_link" pos="0 0 0">
                  <geom name="fa" type="capsule" fromto="0 0 0 0.291 0 0" size="0.05"/>

                  <body name="r_wrist_flex_link" pos="0.321 0 0">
                    <geom name="wf" type="capsule" fromto="0 -0.02 0 0 0.02 0" size="0.01"/>
                    <joint name="r_wrist_flex_joint" type="hinge" pos="0 0 0" axis="0 1 0" range="-1.094 0" damping=".1"/>

                    <body name="r_wrist_roll_link" pos="0 0 0">
                      <joint name="r_wrist_roll_joint" type="hinge" pos="0 0 0" axis="1 0 0" range="-1.5 1.5" damping="0.1" limited="true"/>
                      <!-- tips_arm: the body whose frame position (at the wrist) the
                           observation and the reward read; its two small spheres mark
                           the fork's tips. -->
                      <body name="tips_arm" pos="0 0 0">
                        <geom name="tip_arml" type="sphere" pos="0.1 -0.1 0." size="0.01"/>
                        <geom name="tip_armr" type="sphere" pos="0.1 0.1 0." size="0.01"/>
                      </body>
                      <!-- The pusher fork: a cross bar and two prongs, the arm's only
                           colliding geoms. -->
                      <geom type="capsule" fromto="0 -0.1 0. 0.0 +0.1 0" size="0.02" contype="1" conaffinity="1"/>
                      <geom type="capsule" fromto="0 -0.1 0. 0.1 -0.1 0" size="0.02" contype="1" conaffinity="1"/>
                      <geom type="capsule" fromto="0 +0.1 0. 0.1 +0.1 0." size="0.02" contype="1" conaffinity="1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <!-- The object, resting on the table: an invisible sphere and the visible cylinder
         (which collides), both nearly massless; it slides in y and x (in that joint
         order) with damping 0.5. -->
    <body name="object" pos="0.45 -0.05 -0.275">
      <geom type="sphere" size="0.05 0.05 0.05" density="0.00001" conaffinity="0" rgba="1 1 1 0"/>
      <geom type="cylinder" size="0.05 0.05 0.05" density="0.00001" contype="1" conaffinity="0" rgba="1 1 1 1"/>
      <joint name="obj_slidey" type="slide" pos="0 0 0" axis="0 1 0" range="-10.3213 10.3" damping="0.5"/>
      <joint name="obj_slidex" type="slide" pos="0 0 0" axis="1 0 0" range="-10.3213 10.3" damping="0.5"/>
    </body>

    <!-- The goal: a flat red disc that collides with nothing, on slides like the
         object's (the env keeps it at offset 0, 0). -->
    <body name="goal" pos="0.45 -0.05 -0.3230">
      <geom type="cylinder" size="0.08 0.001 0.1" density="0.00001" contype="0" conaffinity="0" rgba="1 0 0 1"/>
      <joint name="goal_slidey" type="slide" pos="0 0 0" axis="0 1 0" range="-10.3213 10.3" damping="0.5"/>
      <joint name="goal_slidex" type="slide" pos="0 0 0" axis="1 0 0" range="-10.3213 10.3" damping="0.5"/>
    </body>
  </worldbody>

  <!-- One torque motor per arm hinge, gear 1, controls in [-2, 2]. -->
  <actuator>
    <motor joint="r_shoulder_pan_joint" ctrllimited="true" ctrlrange="-2.0 2.0"/>
    <motor joint="r_shoulder_lift_joint" ctrllimited="true" ctrlrange="-2.0 2.0"/>
    <motor joint="r_upper_arm_roll_joint" ctrllimited="true" ctrlrange="-2.0 2.0"/>
    <motor joint="r_elbow_flex_joint" ctrllimited="true" ctrlrange="-2.0 2.0"/>
    <motor joint="r_forearm_roll_joint" ctrllimited="true" ctrlrange="-2.0 2.0"/>
    <motor joint="r_wrist_flex_joint" ctrllimited="true" ctrlrange="-2.0 2.0"/>
    <motor joint="r_wrist_roll_joint" ctrllimited="true" ctrlrange="-2.0 2.0"/>
  </actuator>
</mujoco>
