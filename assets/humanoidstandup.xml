<!--
  HumanoidStandup: Humanoid's 3-D biped, starting on its back on the floor; the task is to
  stand up. Used by the project's HumanoidStandup-v4 task (crates/envs).

  Every physics number below is the value of Gymnasium 0.29.1's humanoidstandup.xml
  (MIT licence), so that this model compiles to a bit-identical MjModel;
  tests/golden/check_models.py proves it. Layout and comments are this project's, and
  the file is assets/humanoid.xml with the reference's differences applied: the model
  name, the torso's height (0.105 instead of 1.4), the tracking camera, and the body
  laid along +x (every position and capsule that pointed down -z in Humanoid points
  along +x here); and left_hip_y's range of -120..20 degrees. Everything else (joints,
  armatures, damping, stiffness, gears, tendons, options, keyframes) is Humanoid's.

  Compiled sizes: nq 24, nv 23, nu 17, nbody 14 (world included; the observation's
  cinert/cvel/cfrc_ext blocks have 14 rows).
  qpos order: root free joint [x y z qw qx qy qz], then the hinges in Humanoid's order:
    abdomen_z, abdomen_y, abdomen_x,
    right_hip_x, right_hip_z, right_hip_y, right_knee,
    left_hip_x, left_hip_z, left_hip_y, left_knee,
    right_shoulder1, right_shoulder2, right_elbow,
    left_shoulder1, left_shoulder2, left_elbow.
  qpos0: torso at z 0.105, identity orientation, hinges 0.
  Actuator order is NOT the joint order (as in Humanoid): abdomen_y, abdomen_z,
  abdomen_x, then the joint order.
-->
<mujoco model="humanoidstandup">
  <!-- Joint ranges in degrees; masses and inertias from the geoms (default density 1000). -->
  <compiler angle="degree" inertiafromgeom="true"/>

  <!-- RK4 at 3 ms with the PGS solver limited to 50 iterations; the env repeats each
       action for 5 steps (dt 0.015). -->
  <option timestep="0.003" integrator="RK4" solver="PGS" iterations="50"/>

  <!-- Five (all-default) keyframes and one user number per geom, as in the reference. -->
  <size nkey="5" nuser_geom="1"/>

  <default>
    <joint armature="1" damping="1" limited="true"/>
    <!-- condim 1 (normal force only) for body geoms; the floor's condim 3 wins in every
         floor contact. Margin 1 mm. Body geoms also collide with one another. -->
    <geom contype="1" conaffinity="1" condim="1" margin="0.001" material="geom" rgba="0.8 0.6 .4 1"/>
    <!-- Every motor takes controls in [-0.4, 0.4]; gears differ per joint. -->
    <motor ctrllimited="true" ctrlrange="-.4 .4"/>

    <!-- The three abdomen hinges: small armature, strong damping. -->
    <default class="abdomen">
      <joint armature="0.02" damping="5"/>
    </default>
    <!-- The hip hinges: armature 0.01, damping 5, stiffness 10 (hip_y overrides). -->
    <default class="hip">
      <joint armature="0.01" damping="5" stiffness="10"/>
    </default>
  </default>

  <!-- Rendering only. -->
  <visual>
    <map fogstart="3" fogend="5"/>
  </visual>

  <!-- Rendering only. Kept so that material/texture indices match the reference. -->
  <asset>
    <texture type="skybox" builtin="gradient" rgb1=".4 .5 .6" rgb2="0 0 0" width="100" height="100"/>
    <texture name="texgeom" type="cube" builtin="flat" mark="cross" width="127" height="1278"
             rgb1="0.8 0.6 0.4" rgb2="0.8 0.6 0.4" markrgb="1 1 1" random="0.01"/>
    <texture name="texplane" type="2d" builtin="checker" rgb1="0 0 0" rgb2="0.8 0.8 0.8" width="100" height="100"/>
    <material name="MatPlane" texture="texplane" texrepeat="60 60" reflectance="0.5" shininess="1" specular="1"/>
    <material name="geom" texture="texgeom" texuniform="true"/>
  </asset>

  <worldbody>
    <light directional="true" pos="0 0 1.3" dir="-0 0 -1.3" diffuse="1 1 1" specular=".1 .1 .1" cutoff="100" exponent="1"/>
    <!-- Ground: condim 3 with friction (1, 0.1, 0.1). -->
    <geom name="floor" type="plane" pos="0 0 0" size="20 20 0.125" condim="3" friction="1 .1 .1"
          material="MatPlane" rgba="0.8 0.9 0.8 1"/>

    <!-- Torso 0.105 m above ground, lying on its back: the body is Humanoid's rotated so
         that its head-to-foot axis runs along +x (head at -x, feet at +x). Free joint
         without armature, damping or stiffness. Its geoms: chest capsule, head sphere
         (user value 258), upper-waist capsule. -->
    <body name="torso" pos="0 0 .105">
      <joint name="root" type="free" pos="0 0 0" armature="0" damping="0" stiffness="0" limited="false"/>
      <geom name="torso1" type="capsule" fromto="0 -.07 0 0 .07 0" size="0.07"/>
      <geom name="head" type="sphere" pos="-.15 0 0" size=".09" user="258"/>
      <geom name="uwaist" type="capsule" fromto=".11 -.06 0 .11 .06 0" size="0.06"/>
      <camera name="track" mode="trackcom" pos="0 -3 .5" xyaxes="1 0 0 0 0 1"/>

      <!-- Lower waist, slightly pitched (quaternion normalised by the compiler).
           Two abdomen hinges 6.5 cm above its centre: yaw (z) and pitch (y). -->
      <body name="lwaist" pos=".21 0 0" quat="1.000 0 -0.002 0">
        <joint name="abdomen_z" class="abdomen" type="hinge" axis="0 0 1" pos="0 0 0.065" range="-45 45" stiffness="20"/>
        <joint name="abdomen_y" class="abdomen" type="hinge" axis="0 1 0" pos="0 0 0.065" range="-75 30" stiffness="10"/>
        <geom name="lwaist" type="capsule" fromto="0 -.06 0 0 .06 0" size="0.06"/>

        <!-- Pelvis, pitched the same way again; abdomen roll (x) hinge 10 cm above it. -->
        <body name="pelvis" pos="0.165 0 0" quat="1.000 0 -0.002 0">
          <joint name="abdomen_x" class="abdomen" type="hinge" axis="1 0 0" pos="0 0 0.1" range="-35 35" stiffness="10"/>
          <geom name="butt" type="capsule" fromto="-.02 -.07 0 -.02 .07 0" size="0.09"/>

          <!-- Right leg: hip (x, z, y hinges at one point), knee, and a spherical foot. -->
          <body name="right_thigh" pos="0 -0.1 0">
            <joint name="right_hip_x" class="hip" type="hinge" axis="1 0 0" pos="0 0 0" range="-25 5"/>
            <joint name="right_hip_z" class="hip" type="hinge" axis="0 0 1" pos="0 0 0" range="-60 35"/>
            <joint name="right_hip_y" class="hip" type="hinge" axis="0 1 0" pos="0 0 0" range="-110 20"
                   armature="0.0080" stiffness="20"/>
            <geom name="right_thigh1" type="capsule" fromto="0 0 0 0.34 0.01 0" size="0.06"/>
            <body name="right_shin" pos="0.403 0.01 0">
              <!-- Knee: armature 0.006, default damping 1, no stiffness. -->
              <joint name="right_knee" type="hinge" axis="0 -1 0" pos="0 0 .02" range="-160 -2" armature="0.0060"/>
              <geom name="right_shin1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <body name="right_foot" pos="0.35 0 -.10">
                <geom name="right_foot" type="sphere" pos="0 0 0.1" size="0.075" user="0"/>
              </body>
            </body>
          </body>

          <!-- Left leg: mirror image of the right (x and z hip axes negated); hip_y armature
               is 0.01 here (0.008 on the right), its range reaches -120 degrees (-110 on
               the right and in Humanoid), and the knee has stiffness 1. -->
          <body name="left_thigh" pos="0 0.1 0">
            <joint name="left_hip_x" class="hip" type="hinge" axis="-1 0 0" pos="0 0 0" range="-25 5"/>
            <joint name="left_hip_z" class="hip" type="hinge" axis="0 0 -1" pos="0 0 0" range="-60 35"/>
            <joint name="left_hip_y" class="hip" type="hinge" axis="0 1 0" pos="0 0 0" range="-120 20"
                   stiffness="20"/>
            <geom name="left_thigh1" type="capsule" fromto="0 0 0 0.34 -0.01 0" size="0.06"/>
            <body name="left_shin" pos="0.403 -0.01 0">
              <joint name="left_knee" type="hinge" axis="0 -1 0" pos="0 0 .02" range="-160 -2"
                     armature="0.0060" stiffness="1"/>
              <geom name="left_shin1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <body name="left_foot" pos="0.35 0 -.1">
                <geom name="left_foot" type="sphere" pos="0 0 0.1" size="0.075" user="0"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Right arm: two shoulder hinges (stiffness 1), an elbow, a spherical hand. -->
      <body name="right_upper_arm" pos="0 -0.17 0.06">
        <joint name="right_shoulder1" type="hinge" axis="2 1 1" pos="0 0 0" range="-85 60" armature="0.0068" stiffness="1"/>
        <joint name="right_shoulder2" type="hinge" axis="0 -1 1" pos="0 0 0" range="-85 60" armature="0.0051" stiffness="1"/>
        <geom name="right_uarm1" type="capsule" fromto="0 0 0 .16 -.16 -.16" size="0.04 0.16"/>
        <body name="right_lower_arm" pos=".18 -.18 -.18">
          <joint name="right_elbow" type="hinge" axis="0 -1 1" pos="0 0 0" range="-90 50" armature="0.0028" stiffness="0"/>
          <geom name="right_larm" type="capsule" fromto="0.01 0.01 0.01 .17 .17 .17" size="0.031"/>
          <geom name="right_hand" type="sphere" pos=".18 .18 .18" size="0.04"/>
          <!-- An unnamed camera at the right elbow (rendering only). -->
          <camera pos="0 0 0"/>
        </body>
      </body>

      <!-- Left arm: mirror image of the right. -->
      <body name="left_upper_arm" pos="0 0.17 0.06">
        <joint name="left_shoulder1" type="hinge" axis="2 -1 1" pos="0 0 0" range="-60 85" armature="0.0068" stiffness="1"/>
        <joint name="left_shoulder2" type="hinge" axis="0 1 1" pos="0 0 0" range="-60 85" armature="0.0051" stiffness="1"/>
        <geom name="left_uarm1" type="capsule" fromto="0 0 0 .16 .16 -.16" size="0.04 0.16"/>
        <body name="left_lower_arm" pos=".18 .18 -.18">
          <joint name="left_elbow" type="hinge" axis="0 -1 -1" pos="0 0 0" range="-90 50" armature="0.0028" stiffness="0"/>
          <geom name="left_larm" type="capsule" fromto="0.01 -0.01 0.01 .17 -.17 .17" size="0.031"/>
          <geom name="left_hand" type="sphere" pos=".18 -.18 .18" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Fixed tendons coupling each hip pitch to its knee (length = knee - hip_y).
       They carry no actuator, stiffness or limit here; they are part of the compiled
       model (and its order: left first) all the same. -->
  <tendon>
    <fixed name="left_hipknee">
      <joint joint="left_hip_y" coef="-1"/>
      <joint joint="left_knee" coef="1"/>
    </fixed>
    <fixed name="right_hipknee">
      <joint joint="right_hip_y" coef="-1"/>
      <joint joint="right_knee" coef="1"/>
    </fixed>
  </tendon>

  <!-- Torque motors, gears as in Gymnasium Humanoid-v4: abdomen 100, hip x/z 100,
       hip y 300, knee 200, arms 25. Note the abdomen order y, z, x. -->
  <actuator>
    <motor name="abdomen_y" joint="abdomen_y" gear="100"/>
    <motor name="abdomen_z" joint="abdomen_z" gear="100"/>
    <motor name="abdomen_x" joint="abdomen_x" gear="100"/>
    <motor name="right_hip_x" joint="right_hip_x" gear="100"/>
    <motor name="right_hip_z" joint="right_hip_z" gear="100"/>
    <motor name="right_hip_y" joint="right_hip_y" gear="300"/>
    <motor name="right_knee" joint="right_knee" gear="200"/>
    <motor name="left_hip_x" joint="left_hip_x" gear="100"/>
    <motor name="left_hip_z" joint="left_hip_z" gear="100"/>
    <motor name="left_hip_y" joint="left_hip_y" gear="300"/>
    <motor name="left_knee" joint="left_knee" gear="200"/>
    <motor name="right_shoulder1" joint="right_shoulder1" gear="25"/>
    <motor name="right_shoulder2" joint="right_shoulder2" gear="25"/>
    <motor name="right_elbow" joint="right_elbow" gear="25"/>
    <motor name="left_shoulder1" joint="left_shoulder1" gear="25"/>
    <motor name="left_shoulder2" joint="left_shoulder2" gear="25"/>
    <motor name="left_elbow" joint="left_elbow" gear="25"/>
  </actuator>
</mujoco>
