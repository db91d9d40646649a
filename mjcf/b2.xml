<!--
  Unitree B2 quadruped for gaitforge: primitive geoms only (no meshes), written from the
  figures below.

  Figures (docs/robots.md, "Unitree B2"; source: Unitree's own B2 robot description):
    total mass 83.5 kg. Sum of the table's link masses: trunk 40.84 + 4 x (hip 2.529 +
      thigh 7.455 + calf 0.679) = 83.492 kg, i.e. within 0.008 kg (rounding),
      so there is no remainder to place; the model's total is 83.492 kg.
    trunk 40.84 kg: box .25 x .14 x .075 (half sizes); masses box 26.911 + ballast 13.929.
    hip (abduction) joints at (+-0.3285, +-0.072, 0) in the trunk frame, axis x;
    thigh joint (axis y) 0.11973 m outboard of the hip joint; calf joint (axis y) 0.35 m below
      the thigh joint, foot centre 0.35 m below the calf joint (links straight down at angle 0);
    foot sphere radius 0.032 m;
    joint ranges (rad): hip +-0.87, thigh -0.94 .. 4.69, calf -2.82 .. -0.43;
    torque limits (N m): hip 200.0, thigh 200.0, calf 300.0;
    nominal pose (hip, thigh, calf) = (0.0, 0.8, -1.5) rad.
  Ours (not in the table): link shapes and radii; each thigh is a knee-motor cylinder at the hip end
    (4.0 kg) plus a capsule (3.455 kg), each calf a capsule (0.579 kg) plus the foot sphere
    (0.1 kg); the trunk carries an inner ballast box "trunk_ballast" (13.929 kg of the
    40.84 kg, inside the trunk box so the collision envelope is unchanged) placed so that the
    whole robot's centre of mass lies midway between the hips in the stand pose (without it the legs,
    whose knees point backwards, put the COM 2.5 cm behind and the robot sits back and pitches).
  Standing: rigid-leg base height in the stand pose 0.5435 m (keyframe); under the PD gains of
    configs/robots/b2.toml (Kp 600.0, Kd 20.0) it settles at 0.522 m; base_height_target 0.52.
    The table's base z 0.58 cannot be a standing height for this pose: with 0.35/0.35 links and
    a 0.032 foot the rigid legs reach only 0.5435 m, so 0.58 must be a spawn height; we use the
    settled height.

  Conventions (gaitforge; the Rust environment relies on them):
    - one free-jointed root body "base" (freejoint "root"); keyframe "stand" = standing pose
      (base at the rigid-leg standing height, identity quat, nominal joint angles, feet touching).
    - one <motor> per joint, gear 1, ctrlrange = +-torque limit, named like the joint without
      "_joint", in joint order. No gains in MuJoCo: PD tau = Kp (q* - q) - Kd qdot is computed
      outside and written to ctrl. Joint damping 0, frictionloss 0, armature 0.1 (reflected rotor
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
<mujoco model="b2">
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
    <joint limited="true" armature="0.1" damping="0" frictionloss="0"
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
    <body name="base" pos="0 0 0.752">
      <freejoint name="root"/>
      <geom name="trunk" type="box" size="0.25 0.14 0.075" mass="26.91"/>
      <geom name="trunk_ballast" class="mass_only" type="box" size="0.08 0.1 0.05" pos="0.15 0 0" mass="13.93"/>

      <body name="FL_hip" pos="0.3285 0.072 0">
        <joint name="FL_hip_joint" axis="1 0 0" range="-0.87 0.87"/>
        <geom name="FL_hip_geom" type="cylinder" size="0.07 0.04" pos="0 0.05 0" zaxis="0 1 0" mass="2.529"/>
        <body name="FL_thigh" pos="0 0.11973 0">
          <joint name="FL_thigh_joint" axis="0 1 0" range="-0.94 4.69"/>
          <geom name="FL_thigh_motor" class="mass_only" type="cylinder" size="0.065 0.03" pos="0 0 0" zaxis="0 1 0" mass="4"/>
          <geom name="FL_thigh_link" type="capsule" size="0.035" fromto="0 0 0 0 0 -0.35" mass="3.455"/>
          <body name="FL_calf" pos="0 0 -0.35">
            <joint name="FL_calf_joint" axis="0 1 0" range="-2.82 -0.43"/>
            <geom name="FL_calf_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.318" mass="0.579"/>
            <geom name="FL_foot" class="foot" size="0.027" pos="0 0 -0.35" mass="0.1"/>
            <site name="FL_foot_site" pos="0 0 -0.35" size="0.016"/>
          </body>
        </body>
      </body>

      <body name="FR_hip" pos="0.3285 -0.072 0">
        <joint name="FR_hip_joint" axis="1 0 0" range="-0.87 0.87"/>
        <geom name="FR_hip_geom" type="cylinder" size="0.07 0.04" pos="0 -0.05 0" zaxis="0 1 0" mass="2.529"/>
        <body name="FR_thigh" pos="0 -0.11973 0">
          <joint name="FR_thigh_joint" axis="0 1 0" range="-0.94 4.69"/>
          <geom name="FR_thigh_motor" class="mass_only" type="cylinder" size="0.065 0.03" pos="0 0 0" zaxis="0 1 0" mass="4"/>
          <geom name="FR_thigh_link" type="capsule" size="0.035" fromto="0 0 0 0 0 -0.35" mass="3.455"/>
          <body name="FR_calf" pos="0 0 -0.35">
            <joint name="FR_calf_joint" axis="0 1 0" range="-2.82 -0.43"/>
            <geom name="FR_calf_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.318" mass="0.579"/>
            <geom name="FR_foot" class="foot" size="0.027" pos="0 0 -0.35" mass="0.1"/>
            <site name="FR_foot_site" pos="0 0 -0.35" size="0.016"/>
          </body>
        </body>
      </body>

      <body name="RL_hip" pos="-0.3285 0.072 0">
        <joint name="RL_hip_joint" axis="1 0 0" range="-0.87 0.87"/>
        <geom name="RL_hip_geom" type="cylinder" size="0.07 0.04" pos="0 0.05 0" zaxis="0 1 0" mass="2.529"/>
        <body name="RL_thigh" pos="0 0.11973 0">
          <joint name="RL_thigh_joint" axis="0 1 0" range="-0.94 4.69"/>
          <geom name="RL_thigh_motor" class="mass_only" type="cylinder" size="0.065 0.03" pos="0 0 0" zaxis="0 1 0" mass="4"/>
          <geom name="RL_thigh_link" type="capsule" size="0.035" fromto="0 0 0 0 0 -0.35" mass="3.455"/>
          <body name="RL_calf" pos="0 0 -0.35">
            <joint name="RL_calf_joint" axis="0 1 0" range="-2.82 -0.43"/>
            <geom name="RL_calf_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.318" mass="0.579"/>
            <geom name="RL_foot" class="foot" size="0.027" pos="0 0 -0.35" mass="0.1"/>
            <site name="RL_foot_site" pos="0 0 -0.35" size="0.016"/>
          </body>
        </body>
      </body>

      <body name="RR_hip" pos="-0.3285 -0.072 0">
        <joint name="RR_hip_joint" axis="1 0 0" range="-0.87 0.87"/>
        <geom name="RR_hip_geom" type="cylinder" size="0.07 0.04" pos="0 -0.05 0" zaxis="0 1 0" mass="2.529"/>
        <body name="RR_thigh" pos="0 -0.11973 0">
          <joint name="RR_thigh_joint" axis="0 1 0" range="-0.94 4.69"/>
          <geom name="RR_thigh_motor" class="mass_only" type="cylinder" size="0.065 0.03" pos="0 0 0" zaxis="0 1 0" mass="4"/>
          <geom name="RR_thigh_link" type="capsule" size="0.035" fromto="0 0 0 0 0 -0.35" mass="3.455"/>
          <body name="RR_calf" pos="0 0 -0.35">
            <joint name="RR_calf_joint" axis="0 1 0" range="-2.82 -0.43"/>
            <geom name="RR_calf_link" type="capsule" size="0.02" fromto="0 0 0 0 0 -0.318" mass="0.579"/>
            <geom name="RR_foot" class="foot" size="0.027" pos="0 0 -0.35" mass="0.1"/>
            <site name="RR_foot_site" pos="0 0 -0.35" size="0.016"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- torque motors, gear 1; PD is computed outside MuJoCo and written to ctrl -->
    <motor name="FL_hip" joint="FL_hip_joint" ctrlrange="-200 200"/>
    <motor name="FL_thigh" joint="FL_thigh_joint" ctrlrange="-200 200"/>
    <motor name="FL_calf" joint="FL_calf_joint" ctrlrange="-300 300"/>
    <motor name="FR_hip" joint="FR_hip_joint" ctrlrange="-200 200"/>
    <motor name="FR_thigh" joint="FR_thigh_joint" ctrlrange="-200 200"/>
    <motor name="FR_calf" joint="FR_calf_joint" ctrlrange="-300 300"/>
    <motor name="RL_hip" joint="RL_hip_joint" ctrlrange="-200 200"/>
    <motor name="RL_thigh" joint="RL_thigh_joint" ctrlrange="-200 200"/>
    <motor name="RL_calf" joint="RL_calf_joint" ctrlrange="-300 300"/>
    <motor name="RR_hip" joint="RR_hip_joint" ctrlrange="-200 200"/>
    <motor name="RR_thigh" joint="RR_thigh_joint" ctrlrange="-200 200"/>
    <motor name="RR_calf" joint="RR_calf_joint" ctrlrange="-300 300"/>
  </actuator>

  <keyframe>
    <key name="stand" qpos="0 0 0.5435 1 0 0 0
                             0 0.8 -1.5
                             0 0.8 -1.5
                             0 0.8 -1.5
                             0 0.8 -1.5"/>
  </keyframe>
</mujoco>
