<!--
  18-DoF hexapod for gaitforge (the paper's "HEX"): our own design, primitive geoms only.

  Figures (all ours):
    total mass 8.00 kg = body 3.50 kg (box 0.5 x 0.3 x 0.08 m, 2.3 kg, with six yaw motors of
      0.2 kg at the leg mounts) + 6 legs x 0.75 kg:
      coxa 0.25 kg (link 0.05 + hip-pitch motor 0.2), femur 0.35 kg (link 0.1 +
      knee motor 0.25), tibia 0.15 kg (link 0.12 + foot 0.03).
    legs LF, LM, LH, RF, RM, RH; mounts (x, y) in the body frame and outward direction (from +x,
      counter-clockwise): LF (0.22, 0.13) 45 deg, LM (0, 0.15) 90 deg, LH (-0.22, 0.13) 135 deg,
      RF (0.22, -0.13) -45 deg, RM (0, -0.15) -90 deg, RH (-0.22, -0.13) -135 deg; all at body z 0.
    per leg, in its mount frame (x outward, z up): yaw joint (axis z) at the mount; coxa 0.06 m to the
      hip-pitch joint; femur 0.16 m to the knee; tibia 0.26 m to the foot centre; foot sphere radius 0.02 m.
    joint signs: yaw positive = counter-clockwise seen from above (same sense on both sides); pitch and
      knee axes are -y of the leg frame, so positive lifts the link (femur up, tibia up/outward). At all
      angles 0 the leg is straight and horizontal.
    joint ranges (rad): yaw +-0.785, pitch -1.0 .. 1.6, knee -2.8 .. 0.5.
    torque limits (N m): yaw 15.0, pitch 25.0, knee 25.0.
    nominal pose (yaw, pitch, knee) = (0.0, 0.3, -1.75) rad: femur 17 deg up, tibia 83 deg below
      horizontal, feet 0.244 m out from the mounts (stance about 0.78 x 0.79 m).
    standing: rigid-leg base height 0.2308 m (keyframe "stand"); under Kp 80 / Kd 1 (the paper's gains) it
      settles at 0.226 m; base_height_target 0.226. Body underside at about 0.19 m.
    tripods: {LF, RM, LH} and {RF, LM, RH}.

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
    - feet: sphere geom "<leg>_foot" in the tibia body, site "<leg>_foot_site" at its centre,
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
<mujoco model="hexapod">
  <compiler angle="radian" inertiafromgeom="true" autolimits="true"/>
  <!-- midphase off: the ground's bounding box is the whole terrain, so MuJoCo's per-body
       bounding-volume tree never prunes a robot geom against it and only costs time
       (bench sim on the curriculum: collision 41 % -> 36 % of the step, docs/bench.md). It
       decides which pairs are tested, never which contacts exist. -->
  <option timestep="0.005" integrator="implicitfast" cone="pyramidal">
    <flag midphase="disable"/>
  </option>
  <!-- Per-env scratch (contacts, constraints, stack). MuJoCo's default arena is ~14 MB per
       mjData; standing uses ~50 KB. 1 MB was too small on the curriculum terrain: a hexapod
       whose legs and body lie on rough cells made 378 contacts (nefc 1512), and the solver's
       stack allocation then failed, which MuJoCo treats as a fatal error, not a warning. 4 MB
       holds ~1,200 contacts; pages the arena never touches stay unallocated. -->
  <size memory="4M"/>

  <default>
    <!-- robot geoms: contype 1 / conaffinity 0, so they never collide with each other but do
         collide with any world geom whose conaffinity has bit 0 set (floor, terrain). -->
    <geom contype="1" conaffinity="0" condim="3" friction="0.8 0.005 0.0001" rgba="0.3 0.35 0.3 1"/>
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

    <!-- written pose = qpos0: all joint angles 0 (legs straight out, horizontal), base 5 cm above
         the standing height; reset from keyframe "stand". -->
    <body name="base" pos="0 0 0.2808">
      <freejoint name="root"/>
      <geom name="body" type="box" size="0.25 0.15 0.04" mass="2.3" rgba="0.95 0.5 0.1 1"/>
      <geom name="LF_yaw_motor" class="mass_only" type="cylinder" size="0.03 0.03" pos="0.22 0.13 0" mass="0.2"/>
      <geom name="LM_yaw_motor" class="mass_only" type="cylinder" size="0.03 0.03" pos="0 0.15 0" mass="0.2"/>
      <geom name="LH_yaw_motor" class="mass_only" type="cylinder" size="0.03 0.03" pos="-0.22 0.13 0" mass="0.2"/>
      <geom name="RF_yaw_motor" class="mass_only" type="cylinder" size="0.03 0.03" pos="0.22 -0.13 0" mass="0.2"/>
      <geom name="RM_yaw_motor" class="mass_only" type="cylinder" size="0.03 0.03" pos="0 -0.15 0" mass="0.2"/>
      <geom name="RH_yaw_motor" class="mass_only" type="cylinder" size="0.03 0.03" pos="-0.22 -0.13 0" mass="0.2"/>

      <!-- LF: leg frame x points outward (45 deg from body +x), z up -->
      <body name="LF_coxa" pos="0.22 0.13 0" euler="0 0 0.785398">
        <joint name="LF_yaw_joint" axis="0 0 1" range="-0.785 0.785"/>
        <geom name="LF_coxa_link" type="box" size="0.03 0.02 0.015" pos="0.03 0 0" mass="0.05"/>
        <geom name="LF_pitch_motor" class="mass_only" type="cylinder" size="0.03 0.025" pos="0.06 0 0" zaxis="0 1 0" mass="0.2"/>
        <body name="LF_femur" pos="0.06 0 0">
          <joint name="LF_pitch_joint" axis="0 -1 0" range="-1 1.6"/>
          <geom name="LF_femur_link" type="capsule" size="0.018" fromto="0 0 0 0.16 0 0" mass="0.1"/>
          <geom name="LF_knee_motor" class="mass_only" type="cylinder" size="0.028 0.022" pos="0.16 0 0" zaxis="0 1 0" mass="0.25"/>
          <body name="LF_tibia" pos="0.16 0 0">
            <joint name="LF_knee_joint" axis="0 -1 0" range="-2.8 0.5"/>
            <geom name="LF_tibia_link" type="capsule" size="0.014" fromto="0 0 0 0.24 0 0" mass="0.12"/>
            <geom name="LF_foot" class="foot" size="0.015" pos="0.26 0 0" mass="0.03"/>
            <site name="LF_foot_site" pos="0.26 0 0" size="0.01"/>
          </body>
        </body>
      </body>

      <!-- LM: leg frame x points outward (90 deg from body +x), z up -->
      <body name="LM_coxa" pos="0 0.15 0" euler="0 0 1.5708">
        <joint name="LM_yaw_joint" axis="0 0 1" range="-0.785 0.785"/>
        <geom name="LM_coxa_link" type="box" size="0.03 0.02 0.015" pos="0.03 0 0" mass="0.05"/>
        <geom name="LM_pitch_motor" class="mass_only" type="cylinder" size="0.03 0.025" pos="0.06 0 0" zaxis="0 1 0" mass="0.2"/>
        <body name="LM_femur" pos="0.06 0 0">
          <joint name="LM_pitch_joint" axis="0 -1 0" range="-1 1.6"/>
          <geom name="LM_femur_link" type="capsule" size="0.018" fromto="0 0 0 0.16 0 0" mass="0.1"/>
          <geom name="LM_knee_motor" class="mass_only" type="cylinder" size="0.028 0.022" pos="0.16 0 0" zaxis="0 1 0" mass="0.25"/>
          <body name="LM_tibia" pos="0.16 0 0">
            <joint name="LM_knee_joint" axis="0 -1 0" range="-2.8 0.5"/>
            <geom name="LM_tibia_link" type="capsule" size="0.014" fromto="0 0 0 0.24 0 0" mass="0.12"/>
            <geom name="LM_foot" class="foot" size="0.015" pos="0.26 0 0" mass="0.03"/>
            <site name="LM_foot_site" pos="0.26 0 0" size="0.01"/>
          </body>
        </body>
      </body>

      <!-- LH: leg frame x points outward (135 deg from body +x), z up -->
      <body name="LH_coxa" pos="-0.22 0.13 0" euler="0 0 2.35619">
        <joint name="LH_yaw_joint" axis="0 0 1" range="-0.785 0.785"/>
        <geom name="LH_coxa_link" type="box" size="0.03 0.02 0.015" pos="0.03 0 0" mass="0.05"/>
        <geom name="LH_pitch_motor" class="mass_only" type="cylinder" size="0.03 0.025" pos="0.06 0 0" zaxis="0 1 0" mass="0.2"/>
        <body name="LH_femur" pos="0.06 0 0">
          <joint name="LH_pitch_joint" axis="0 -1 0" range="-1 1.6"/>
          <geom name="LH_femur_link" type="capsule" size="0.018" fromto="0 0 0 0.16 0 0" mass="0.1"/>
          <geom name="LH_knee_motor" class="mass_only" type="cylinder" size="0.028 0.022" pos="0.16 0 0" zaxis="0 1 0" mass="0.25"/>
          <body name="LH_tibia" pos="0.16 0 0">
            <joint name="LH_knee_joint" axis="0 -1 0" range="-2.8 0.5"/>
            <geom name="LH_tibia_link" type="capsule" size="0.014" fromto="0 0 0 0.24 0 0" mass="0.12"/>
            <geom name="LH_foot" class="foot" size="0.015" pos="0.26 0 0" mass="0.03"/>
            <site name="LH_foot_site" pos="0.26 0 0" size="0.01"/>
          </body>
        </body>
      </body>

      <!-- RF: leg frame x points outward (-45 deg from body +x), z up -->
      <body name="RF_coxa" pos="0.22 -0.13 0" euler="0 0 -0.785398">
        <joint name="RF_yaw_joint" axis="0 0 1" range="-0.785 0.785"/>
        <geom name="RF_coxa_link" type="box" size="0.03 0.02 0.015" pos="0.03 0 0" mass="0.05"/>
        <geom name="RF_pitch_motor" class="mass_only" type="cylinder" size="0.03 0.025" pos="0.06 0 0" zaxis="0 1 0" mass="0.2"/>
        <body name="RF_femur" pos="0.06 0 0">
          <joint name="RF_pitch_joint" axis="0 -1 0" range="-1 1.6"/>
          <geom name="RF_femur_link" type="capsule" size="0.018" fromto="0 0 0 0.16 0 0" mass="0.1"/>
          <geom name="RF_knee_motor" class="mass_only" type="cylinder" size="0.028 0.022" pos="0.16 0 0" zaxis="0 1 0" mass="0.25"/>
          <body name="RF_tibia" pos="0.16 0 0">
            <joint name="RF_knee_joint" axis="0 -1 0" range="-2.8 0.5"/>
            <geom name="RF_tibia_link" type="capsule" size="0.014" fromto="0 0 0 0.24 0 0" mass="0.12"/>
            <geom name="RF_foot" class="foot" size="0.015" pos="0.26 0 0" mass="0.03"/>
            <site name="RF_foot_site" pos="0.26 0 0" size="0.01"/>
          </body>
        </body>
      </body>

      <!-- RM: leg frame x points outward (-90 deg from body +x), z up -->
      <body name="RM_coxa" pos="0 -0.15 0" euler="0 0 -1.5708">
        <joint name="RM_yaw_joint" axis="0 0 1" range="-0.785 0.785"/>
        <geom name="RM_coxa_link" type="box" size="0.03 0.02 0.015" pos="0.03 0 0" mass="0.05"/>
        <geom name="RM_pitch_motor" class="mass_only" type="cylinder" size="0.03 0.025" pos="0.06 0 0" zaxis="0 1 0" mass="0.2"/>
        <body name="RM_femur" pos="0.06 0 0">
          <joint name="RM_pitch_joint" axis="0 -1 0" range="-1 1.6"/>
          <geom name="RM_femur_link" type="capsule" size="0.018" fromto="0 0 0 0.16 0 0" mass="0.1"/>
          <geom name="RM_knee_motor" class="mass_only" type="cylinder" size="0.028 0.022" pos="0.16 0 0" zaxis="0 1 0" mass="0.25"/>
          <body name="RM_tibia" pos="0.16 0 0">
            <joint name="RM_knee_joint" axis="0 -1 0" range="-2.8 0.5"/>
            <geom name="RM_tibia_link" type="capsule" size="0.014" fromto="0 0 0 0.24 0 0" mass="0.12"/>
            <geom name="RM_foot" class="foot" size="0.015" pos="0.26 0 0" mass="0.03"/>
            <site name="RM_foot_site" pos="0.26 0 0" size="0.01"/>
          </body>
        </body>
      </body>

      <!-- RH: leg frame x points outward (-135 deg from body +x), z up -->
      <body name="RH_coxa" pos="-0.22 -0.13 0" euler="0 0 -2.35619">
        <joint name="RH_yaw_joint" axis="0 0 1" range="-0.785 0.785"/>
        <geom name="RH_coxa_link" type="box" size="0.03 0.02 0.015" pos="0.03 0 0" mass="0.05"/>
        <geom name="RH_pitch_motor" class="mass_only" type="cylinder" size="0.03 0.025" pos="0.06 0 0" zaxis="0 1 0" mass="0.2"/>
        <body name="RH_femur" pos="0.06 0 0">
          <joint name="RH_pitch_joint" axis="0 -1 0" range="-1 1.6"/>
          <geom name="RH_femur_link" type="capsule" size="0.018" fromto="0 0 0 0.16 0 0" mass="0.1"/>
          <geom name="RH_knee_motor" class="mass_only" type="cylinder" size="0.028 0.022" pos="0.16 0 0" zaxis="0 1 0" mass="0.25"/>
          <body name="RH_tibia" pos="0.16 0 0">
            <joint name="RH_knee_joint" axis="0 -1 0" range="-2.8 0.5"/>
            <geom name="RH_tibia_link" type="capsule" size="0.014" fromto="0 0 0 0.24 0 0" mass="0.12"/>
            <geom name="RH_foot" class="foot" size="0.015" pos="0.26 0 0" mass="0.03"/>
            <site name="RH_foot_site" pos="0.26 0 0" size="0.01"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- torque motors, gear 1; PD is computed outside MuJoCo and written to ctrl -->
    <motor name="LF_yaw" joint="LF_yaw_joint" ctrlrange="-15 15"/>
    <motor name="LF_pitch" joint="LF_pitch_joint" ctrlrange="-25 25"/>
    <motor name="LF_knee" joint="LF_knee_joint" ctrlrange="-25 25"/>
    <motor name="LM_yaw" joint="LM_yaw_joint" ctrlrange="-15 15"/>
    <motor name="LM_pitch" joint="LM_pitch_joint" ctrlrange="-25 25"/>
    <motor name="LM_knee" joint="LM_knee_joint" ctrlrange="-25 25"/>
    <motor name="LH_yaw" joint="LH_yaw_joint" ctrlrange="-15 15"/>
    <motor name="LH_pitch" joint="LH_pitch_joint" ctrlrange="-25 25"/>
    <motor name="LH_knee" joint="LH_knee_joint" ctrlrange="-25 25"/>
    <motor name="RF_yaw" joint="RF_yaw_joint" ctrlrange="-15 15"/>
    <motor name="RF_pitch" joint="RF_pitch_joint" ctrlrange="-25 25"/>
    <motor name="RF_knee" joint="RF_knee_joint" ctrlrange="-25 25"/>
    <motor name="RM_yaw" joint="RM_yaw_joint" ctrlrange="-15 15"/>
    <motor name="RM_pitch" joint="RM_pitch_joint" ctrlrange="-25 25"/>
    <motor name="RM_knee" joint="RM_knee_joint" ctrlrange="-25 25"/>
    <motor name="RH_yaw" joint="RH_yaw_joint" ctrlrange="-15 15"/>
    <motor name="RH_pitch" joint="RH_pitch_joint" ctrlrange="-25 25"/>
    <motor name="RH_knee" joint="RH_knee_joint" ctrlrange="-25 25"/>
  </actuator>

  <keyframe>
    <key name="stand" qpos="0 0 0.2308 1 0 0 0
                             0 0.3 -1.75
                             0 0.3 -1.75
                             0 0.3 -1.75
                             0 0.3 -1.75
                             0 0.3 -1.75
                             0 0.3 -1.75"/>
  </keyframe>
</mujoco>
