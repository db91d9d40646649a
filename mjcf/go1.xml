<!--
  Unitree GO1 quadruped for gaitforge: primitive geoms only (no meshes), written from the
  figures below.

  Figures (docs/robots.md, "Unitree Go1"; source: MuJoCo Menagerie unitree_go1):
    total mass 12.74 kg. Sum of the table's link masses: trunk 5.204 + 4 x (hip 0.68 +
      thigh 1.009 + calf 0.196) = 12.744 kg, i.e. within 0.004 kg (rounding),
      so there is no remainder to place; the model's total is 12.744 kg.
    trunk 5.204 kg: box .125 x .04 x .057 (half sizes) plus two cylinders r .046, half length .06, axis y,
      at x = +-.1881 (the hip-motor housings; the table says '+2 cylinders', sizes ours);
      masses box 1.661 + cylinders 2 x 0.6 + ballast 2.343.
    hip (abduction) joints at (+-0.1881, +-0.04675, 0) in the trunk frame, axis x;
    thigh joint (axis y) 0.08 m outboard of the hip joint; calf joint (axis y) 0.213 m below
      the thigh joint, foot centre 0.213 m below the calf joint (links straight down at angle 0);
    foot sphere radius 0.023 m;
    joint ranges (rad): hip +-0.863, thigh -0.686 .. 4.501, calf -2.818 .. -0.888;
    torque limits (N m): hip 23.7, thigh 23.7, calf 35.55;
    nominal pose (hip, thigh, calf) = (0.0, 0.9, -1.8) rad.
  Ours (not in the table): link shapes and radii; each thigh is a knee-motor cylinder at the hip end
    (0.55 kg) plus a capsule (0.459 kg), each calf a capsule (0.156 kg) plus the foot sphere
    (0.04 kg); the trunk carries an inner ballast box "trunk_ballast" (2.343 kg of the
    5.204 kg, inside the trunk box so the collision envelope is unchanged) placed so that the
    whole robot's centre of mass lies midway between the hips in the stand pose (without it the legs,
    whose knees point backwards, put the COM 1.7 cm behind and the robot sits back and pitches).
  Standing: rigid-leg base height in the stand pose 0.2878 m (keyframe); under the PD gains of
    configs/robots/go1.toml (Kp 60.0, Kd 1.5) it settles at 0.270 m; base_height_target 0.27.
    0.27 is the table's figure and matches the settled height.

  Conventions (gaitforge; the Rust environment relies on them):
    - one free-jointed root body "base" (freejoint "root"); keyframe "stand" = standing pose
      (base at the rigid-leg standing height, identity quat, nominal joint angles, feet touching).
    - one <motor> per joint, gear 1, ctrlrange = +-torque limit, named like the joint without
      "_joint", in joint order. No gains in MuJoCo: PD tau = Kp (q* - q) - Kd qdot is computed
      outside and written to ctrl. Joint damping 0, frictionloss 0, armature 0.01 (reflected rotor
      inertia, ours).
    - joint limits: limited, solreflimit "0.01 1" (time constant 2 dt, the stiffest MuJoCo allows
      at dt 0.005), solimplimit "0.95 0.99 0.001": a torque held against a stop gives < 0.005 rad
      of penetration. A joint that reaches a stop at speed v overshoots by about v*dt (limits
      act from the step after the crossing), so only slew-limited commands stay within ~0.02 rad.
    - feet: sphere geom "<leg>_foot" in the calf body, site "<leg>_foot_site" at its centre,
      friction "1 0.005 0.0001", condim 3. The foot geom has margin 0.005 and size = foot radius -
      0.005: contacts act from 5 mm out, so the foot rests on its full radius (the figure given here) and a
      standing foot's contact reads dist ~ +0.005. The skin catches a landing foot a step earlier: a
      0.3 m drop (2.4 m/s, v*dt = 12 mm per step) penetrates < 8 mm instead of up to ~12-20 mm.
      Foot radius in code = geom_size + geom_margin; foot contact = any contact of the foot geom.
    - collision set: geoms of class "mass_only" (motors, ballast) carry mass but never collide;
      each colliding geom costs MuJoCo a heightfield sub-grid scan per step even in the air, and
      these sit inside or within ~1 cm of a colliding link. The links, base and feet collide.
    - contacts: every other robot geom has contype 1 / conaffinity 0, so robot links never collide with
      each other (rule: (ct1 & ca2) || (ct2 & ca1)) but collide with any world geom whose
      conaffinity has bit 0 set. The only world geom here is the plane "floor": contype 0,
      conaffinity 1, priority 1 (its friction, solref, solimp are used instead of a mix of the
      pair, so ground-friction randomization works by editing the ground geom alone), solref
      "0.01 1" (stiff: time constant 2 dt), solimp "0.95 0.99 0.001". The terrain module turns the
      floor into a heightfield geom of the same name (docs/terrain.md), so the terrain keeps the
      floor's contact attributes (contype, conaffinity, priority, condim, friction, solref,
      solimp) and its material.
    - <option timestep="0.005" integrator="implicitfast" cone="pyramidal"> with midphase off; inertias computed
      from the geoms, link masses set with geom mass= (inertiafromgeom="true").
  Checked with MuJoCo 3.17.0 (Python): mass, 5 s PD stand, 0.3 m drop, commands past the limits.
-->
<mujoco model="go1">
  <compiler angle="radian" inertiafromgeom="true" autolimits="true"/>
  <!-- midphase off: the ground's bounding box is the whole terrain, so MuJoCo's per-body
       bounding-volume tree never prunes a robot geom against it and only costs time
       (bench sim on the curriculum: collision 41 % -> 36 % of the step, docs/bench.md). It
       decides which pairs are tested, never which contacts exist. -->
  <option timestep="0.005" integrator="implicitfast" cone="pyramidal">
    <flag midphase="disable"/>
  </option>
  <!-- Per-env scratch (contacts, constraints, stack). MuJoCo's default arena is ~14 MB per
       mjData; standing uses ~50 KB and rough-terrain walking far less than 1 MB, so 1 MB keeps
       thousands of envs in memory. An overflow is a counted CONTACTFULL/CNSTRFULL warning. -->
  <size memory="1M"/>

  <default>
    <!-- robot geoms: contype 1 / conaffinity 0, so they never collide with each other but do
         collide with any world geom whose conaffinity has bit 0 set (floor, terrain). -->
    <geom contype="1" conaffinity="0" condim="3" friction="0.8 0.005 0.0001" rgba="0.3 0.3 0.35 1"/>
    <joint limited="true" armature="0.01" damping="0" frictionloss="0"
           solreflimit="0.01 1" solimplimit="0.95 0.99 0.001"/>
    <motor ctrllimited="true" gear="1"/>
    <default class="foot">
      <!-- sphere size = foot radius - margin: contacts act from 5 mm out (see header) -->
      <geom type="sphere" margin="0.005" friction="1 0.005 0.0001" condim="3"
            solref="0.01 1" solimp="0.95 0.99 0.001" rgba="0.1 0.1 0.1 1"/>
    </default>
    <default class="mass_only">
      <!-- mass and inertia only, no collisions: motors and ballast that sit inside or beside a
           colliding link. Every colliding geom costs a heightfield test per step, whether or not
           it touches (see the header). -->
      <geom contype="0" conaffinity="0"/>
    </default>
  </default>

  <!-- Looks only, for the renderer (docs/video.md); physics ignores them. A sky, a checkered
       ground whose 0.5 m squares give scale on slopes and steps (the terrain heightfield takes
       the floor's material; the floor's white rgba keeps the default class's colour off the
       texture), and a sun from the front left. The textures are small because
       every model copy carries them. -->
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.62 0.77 0.93" rgb2="0.28 0.42 0.62"
             width="32" height="32"/>
    <texture name="ground" type="2d" builtin="checker" rgb1="0.64 0.63 0.6" rgb2="0.5 0.5 0.48"
             mark="edge" markrgb="0.38 0.38 0.37" width="64" height="64"/>
    <material name="ground" texture="ground" texrepeat="1 1" texuniform="true"/>
  </asset>

  <worldbody>
    <light name="sun" directional="true" pos="0 0 5" dir="0.4 -0.3 -1" diffuse="0.55 0.55 0.55"
           specular="0.1 0.1 0.1" castshadow="false"/>
    <!-- ground: contype 0 / conaffinity 1; priority 1: its friction, solref and solimp (not a
         mix of the pair) set the contact, so ground randomization edits this geom alone -->
    <geom name="floor" type="plane" size="0 0 0.05" contype="0" conaffinity="1" condim="3"
          priority="1" friction="1 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"
          material="ground" rgba="1 1 1 1"/>

    <!-- written pose = qpos0: joint angles 0 (legs straight down), feet 2 cm above the floor.
         qpos0 puts the calf joints outside their range: reset from keyframe "stand". -->
    <body name="base" pos="0 0 0.469">
      <freejoint name="root"/>
      <geom name="trunk" type="box" size="0.125 0.04 0.057" mass="1.661"/>
      <geom name="trunk_front" type="cylinder" size="0.046 0.06" pos="0.1881 0 0" zaxis="0 1 0" mass="0.6"/>
      <geom name="trunk_rear" type="cylinder" size="0.046 0.06" pos="-0.1881 0 0" zaxis="0 1 0" mass="0.6"/>
      <geom name="trunk_ballast" class="mass_only" type="box" size="0.03 0.035 0.035" pos="0.09 0 0" mass="2.343"/>

      <body name="FL_hip" pos="0.1881 0.04675 0">
        <joint name="FL_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom name="FL_hip_geom" type="cylinder" size="0.046 0.025" pos="0 0.035 0" zaxis="0 1 0" mass="0.68"/>
        <body name="FL_thigh" pos="0 0.08 0">
          <joint name="FL_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom name="FL_thigh_motor" class="mass_only" type="cylinder" size="0.04 0.015" pos="0 0 0" zaxis="0 1 0" mass="0.55"/>
          <geom name="FL_thigh_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" mass="0.459"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <joint name="FL_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <geom name="FL_calf_link" type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.156"/>
            <geom name="FL_foot" class="foot" size="0.018" pos="0 0 -0.213" mass="0.04"/>
            <site name="FL_foot_site" pos="0 0 -0.213" size="0.0115"/>
          </body>
        </body>
      </body>

      <body name="FR_hip" pos="0.1881 -0.04675 0">
        <joint name="FR_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom name="FR_hip_geom" type="cylinder" size="0.046 0.025" pos="0 -0.035 0" zaxis="0 1 0" mass="0.68"/>
        <body name="FR_thigh" pos="0 -0.08 0">
          <joint name="FR_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom name="FR_thigh_motor" class="mass_only" type="cylinder" size="0.04 0.015" pos="0 0 0" zaxis="0 1 0" mass="0.55"/>
          <geom name="FR_thigh_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" mass="0.459"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <joint name="FR_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <geom name="FR_calf_link" type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.156"/>
            <geom name="FR_foot" class="foot" size="0.018" pos="0 0 -0.213" mass="0.04"/>
            <site name="FR_foot_site" pos="0 0 -0.213" size="0.0115"/>
          </body>
        </body>
      </body>

      <body name="RL_hip" pos="-0.1881 0.04675 0">
        <joint name="RL_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom name="RL_hip_geom" type="cylinder" size="0.046 0.025" pos="0 0.035 0" zaxis="0 1 0" mass="0.68"/>
        <body name="RL_thigh" pos="0 0.08 0">
          <joint name="RL_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom name="RL_thigh_motor" class="mass_only" type="cylinder" size="0.04 0.015" pos="0 0 0" zaxis="0 1 0" mass="0.55"/>
          <geom name="RL_thigh_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" mass="0.459"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <joint name="RL_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <geom name="RL_calf_link" type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.156"/>
            <geom name="RL_foot" class="foot" size="0.018" pos="0 0 -0.213" mass="0.04"/>
            <site name="RL_foot_site" pos="0 0 -0.213" size="0.0115"/>
          </body>
        </body>
      </body>

      <body name="RR_hip" pos="-0.1881 -0.04675 0">
        <joint name="RR_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom name="RR_hip_geom" type="cylinder" size="0.046 0.025" pos="0 -0.035 0" zaxis="0 1 0" mass="0.68"/>
        <body name="RR_thigh" pos="0 -0.08 0">
          <joint name="RR_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom name="RR_thigh_motor" class="mass_only" type="cylinder" size="0.04 0.015" pos="0 0 0" zaxis="0 1 0" mass="0.55"/>
          <geom name="RR_thigh_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.213" mass="0.459"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <joint name="RR_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <geom name="RR_calf_link" type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.156"/>
            <geom name="RR_foot" class="foot" size="0.018" pos="0 0 -0.213" mass="0.04"/>
            <site name="RR_foot_site" pos="0 0 -0.213" size="0.0115"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- torque motors, gear 1; PD is computed outside MuJoCo and written to ctrl -->
    <motor name="FL_hip" joint="FL_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FL_thigh" joint="FL_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FL_calf" joint="FL_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor name="FR_hip" joint="FR_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FR_thigh" joint="FR_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FR_calf" joint="FR_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor name="RL_hip" joint="RL_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RL_thigh" joint="RL_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RL_calf" joint="RL_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor name="RR_hip" joint="RR_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RR_thigh" joint="RR_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RR_calf" joint="RR_calf_joint" ctrlrange="-35.55 35.55"/>
  </actuator>

  <keyframe>
    <key name="stand" qpos="0 0 0.2878 1 0 0 0
                             0 0.9 -1.8
                             0 0.9 -1.8
                             0 0.9 -1.8
                             0 0.9 -1.8"/>
  </keyframe>
</mujoco>
