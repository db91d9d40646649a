<!-- A small quadruped for the model-swap tests: one kind of actuator per leg (a unit motor, a
     <position> servo, a <general> written as a servo, a motor with gear 2), no floor and no
     <size memory>, as published models often come. Timestep 0.002 s (not gaitforge's 0.005). -->
<mujoco model="bot">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002"/>
  <default>
    <joint damping="0.1" armature="0.01"/>
    <geom friction="0.9" contype="1" conaffinity="1"/>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2"/>
    </default>
  </default>
  <worldbody>
    <body name="torso" pos="0 0 0.3">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.2 0.1 0.04" mass="4"/>
      <geom class="visual" type="sphere" size="0.03" pos="0.2 0 0.03" mass="0"/>
      <body name="FL_thigh" pos="0.15 0.1 0">
        <joint name="FL_hip" axis="0 1 0" range="-1.5 1.5"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.15" size="0.02" mass="0.2"/>
        <body name="FL_shin" pos="0 0 -0.15">
          <joint name="FL_knee" axis="0 1 0" range="-2.5 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.13" size="0.015" mass="0.1"/>
          <geom name="FL_foot" type="sphere" pos="0 0 -0.15" size="0.02" mass="0.05"/>
          <site name="FL_tip" pos="0 0 -0.15"/>
        </body>
      </body>
      <body name="FR_thigh" pos="0.15 -0.1 0">
        <joint name="FR_hip" axis="0 1 0" range="-1.5 1.5"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.15" size="0.02" mass="0.2"/>
        <body name="FR_shin" pos="0 0 -0.15">
          <joint name="FR_knee" axis="0 1 0" range="-2.5 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.13" size="0.015" mass="0.1"/>
          <geom name="FR_foot" type="sphere" pos="0 0 -0.15" size="0.02" mass="0.05"/>
          <site name="FR_tip" pos="0 0 -0.15"/>
        </body>
      </body>
      <body name="RL_thigh" pos="-0.15 0.1 0">
        <joint name="RL_hip" axis="0 1 0" range="-1.5 1.5"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.15" size="0.02" mass="0.2"/>
        <body name="RL_shin" pos="0 0 -0.15">
          <joint name="RL_knee" axis="0 1 0" range="-2.5 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.13" size="0.015" mass="0.1"/>
          <geom name="RL_foot" type="sphere" pos="0 0 -0.15" size="0.02" mass="0.05"/>
          <site name="RL_tip" pos="0 0 -0.15"/>
        </body>
      </body>
      <body name="RR_thigh" pos="-0.15 -0.1 0">
        <joint name="RR_hip" axis="0 1 0" range="-1.5 1.5"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.15" size="0.02" mass="0.2"/>
        <body name="RR_shin" pos="0 0 -0.15">
          <joint name="RR_knee" axis="0 1 0" range="-2.5 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.13" size="0.015" mass="0.1"/>
          <geom name="RR_foot" type="sphere" pos="0 0 -0.15" size="0.02" mass="0.05"/>
          <site name="RR_tip" pos="0 0 -0.15"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="FL_hip" joint="FL_hip" ctrlrange="-10 10"/>
    <motor name="FL_knee" joint="FL_knee" ctrlrange="-10 10"/>
    <position name="FR_hip" joint="FR_hip" kp="40" kv="1" forcerange="-10 10"/>
    <position name="FR_knee" joint="FR_knee" kp="40" kv="1" forcerange="-10 10"/>
    <general name="RL_hip" joint="RL_hip" gainprm="40" biastype="affine" biasprm="0 -40 -1" forcerange="-10 10"/>
    <general name="RL_knee" joint="RL_knee" gainprm="40" biastype="affine" biasprm="0 -40 -1" forcerange="-10 10"/>
    <motor name="RR_hip" joint="RR_hip" gear="2" ctrlrange="-5 5"/>
    <motor name="RR_knee" joint="RR_knee" gear="2" ctrlrange="-5 5"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="0 0 0.27 1 0 0 0  0.6 -1.2  0.6 -1.2  0.6 -1.2  0.6 -1.2"/>
  </keyframe>
</mujoco>
