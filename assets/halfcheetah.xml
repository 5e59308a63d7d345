<!--
  HalfCheetah: a planar two-legged runner (torso with head, back leg and front leg of
  three links each). Used by the project's HalfCheetah-v4 task (crates/envs).

  Every physics number below is the value of Gymnasium 0.29.1's half_cheetah.xml
  (MIT licence), so that this model compiles to a bit-identical MjModel;
  tests/golden/check_models.py proves it. Layout and comments are this project's.

  Compiled sizes: nq 9, nv 9, nu 6, nbody 8 (world included).
  qpos order: rootx, rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot.
  qpos0 is all zeros: the torso's 0.7 m height is its body position, not a joint ref,
  so qpos[1] is the height change from the initial pose.
  Actuator order: bthigh, bshin, bfoot, fthigh, fshin, ffoot (the joint order).
-->
<mujoco model="cheetah">
  <!-- Angles (axisangle, joint ranges) in radians. Inertias from the geoms, then every
       body mass scaled so that the total is 14 kg. -->
  <compiler angle="radian" inertiafromgeom="true" settotalmass="14"/>

  <!-- Euler (the default integrator) at 10 ms; the env repeats each action 5 times
       (dt 0.05). -->
  <option timestep="0.01" gravity="0 0 -9.81"/>

  <!-- One user number per geom (all zero) and a large stack, as in the reference. -->
  <size nstack="300000" nuser_geom="1"/>

  <default>
    <!-- Leg hinges: armature 0.1, a little damping, a spring (stiffness 8, overridden per
         joint) and soft limits. -->
    <joint armature=".1" damping=".01" stiffness="8" limited="true"
           solreflimit=".02 1" solimplimit="0 .8 .03"/>
    <!-- Capsules that collide only with the floor (contype 1, conaffinity 0), sliding
         friction 0.4. -->
    <geom contype="1" conaffinity="0" condim="3" friction=".4 .1 .1"
          solref="0.02 1" solimp="0.0 0.8 0.01" rgba="0.8 0.6 .4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>

    <!-- The planar root (x slide, z slide, pitch hinge): no armature, damping, stiffness
         or limits. -->
    <default class="root">
      <joint armature="0" damping="0" stiffness="0" limited="false" pos="0 0 0"/>
    </default>
  </default>

  <!-- Rendering only. Kept so that material/texture indices match the reference. -->
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2="0 0 0" width="100" height="100"/>
    <texture name="texgeom" type="cube" builtin="flat" mark="cross" width="127" height="1278"
             rgb1="0.8 0.6 0.4" rgb2="0.8 0.6 0.4" markrgb="1 1 1" random="0.01"/>
    <texture name="texplane" type="2d" builtin="checker" rgb1="0 0 0" rgb2="0.8 0.8 0.8" width="100" height="100"/>
    <material name="MatPlane" texture="texplane" texrepeat="60 60" reflectance="0.5" shininess="1" specular="1"/>
    <material name="geom" texture="texgeom" texuniform="true"/>
  </asset>

  <worldbody>
    <light directional="true" pos="0 0 1.3" dir="-0 0 -1.3" diffuse="1 1 1" specular=".1 .1 .1" cutoff="100" exponent="1"/>
    <!-- The floor is the only geom with conaffinity 1, so every contact is leg/floor. -->
    <geom name="floor" type="plane" pos="0 0 0" size="40 40 40" conaffinity="1" condim="3"
          material="MatPlane" rgba="0.8 0.9 0.8 1"/>

    <!-- Torso: a 1 m capsule along x, 0.7 m above the floor, with a tilted head in front. -->
    <body name="torso" pos="0 0 .7">
      <camera name="track" mode="trackcom" pos="0 -3 0.3" xyaxes="1 0 0 0 0 1"/>
      <joint name="rootx" class="root" type="slide" axis="1 0 0"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0"/>
      <geom name="torso" type="capsule" fromto="-.5 0 0 .5 0 0" size="0.046"/>
      <geom name="head" type="capsule" pos=".6 0 .1" axisangle="0 1 0 .87" size="0.046 .15"/>

      <!-- Back leg, hung from the torso's rear end: thigh, shin, foot. -->
      <body name="bthigh" pos="-.5 0 0">
        <joint name="bthigh" type="hinge" axis="0 1 0" pos="0 0 0" range="-.52 1.05" stiffness="240" damping="6"/>
        <geom name="bthigh" type="capsule" pos=".1 0 -.13" axisangle="0 1 0 -3.8" size="0.046 .145"/>
        <body name="bshin" pos=".16 0 -.25">
          <joint name="bshin" type="hinge" axis="0 1 0" pos="0 0 0" range="-.785 .785" stiffness="180" damping="4.5"/>
          <geom name="bshin" type="capsule" pos="-.14 0 -.07" axisangle="0 1 0 -2.03" size="0.046 .15" rgba="0.9 0.6 0.6 1"/>
          <body name="bfoot" pos="-.28 0 -.14">
            <joint name="bfoot" type="hinge" axis="0 1 0" pos="0 0 0" range="-.4 .785" stiffness="120" damping="3"/>
            <geom name="bfoot" type="capsule" pos=".03 0 -.097" axisangle="0 1 0 -.27" size="0.046 .094" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>

      <!-- Front leg, hung from the torso's front end: thigh, shin, foot. -->
      <body name="fthigh" pos=".5 0 0">
        <joint name="fthigh" type="hinge" axis="0 1 0" pos="0 0 0" range="-1 .7" stiffness="180" damping="4.5"/>
        <geom name="fthigh" type="capsule" pos="-.07 0 -.12" axisangle="0 1 0 .52" size="0.046 .133"/>
        <body name="fshin" pos="-.14 0 -.24">
          <joint name="fshin" type="hinge" axis="0 1 0" pos="0 0 0" range="-1.2 .87" stiffness="120" damping="3"/>
          <geom name="fshin" type="capsule" pos=".065 0 -.09" axisangle="0 1 0 -.6" size="0.046 .106" rgba="0.9 0.6 0.6 1"/>
          <body name="ffoot" pos=".13 0 -.18">
            <joint name="ffoot" type="hinge" axis="0 1 0" pos="0 0 0" range="-.5 .5" stiffness="60" damping="1.5"/>
            <geom name="ffoot" type="capsule" pos=".045 0 -.07" axisangle="0 1 0 -.6" size="0.046 .07" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Torque motors in joint order; the gears halve from hip to foot on each leg. -->
  <actuator>
    <motor name="bthigh" joint="bthigh" gear="120"/>
    <motor name="bshin" joint="bshin" gear="90"/>
    <motor name="bfoot" joint="bfoot" gear="60"/>
    <motor name="fthigh" joint="fthigh" gear="120"/>
    <motor name="fshin" joint="fshin" gear="60"/>
    <motor name="ffoot" joint="ffoot" gear="30"/>
  </actuator>
</mujoco>
