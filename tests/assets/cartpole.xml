<mujoco model="cartpole">
  <!-- Cart-pole for tests/ppo_cartpole.rs. A 1 kg cart slides on a rail (x in [-2, 2] m); a
       0.1 kg, 1 m pole hangs from a free hinge on the cart, upright at angle 0 (unstable); a
       motor pushes the cart with 10 N per unit of control, control clipped to [-1, 1].
       No contacts: every geom has contype = conaffinity = 0. -->
  <option timestep="0.01" integrator="RK4"/>
  <default>
    <joint damping="0.05"/>
    <geom contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <geom name="rail" type="capsule" fromto="-2 0 0 2 0 0" size="0.02"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" range="-2 2" limited="true"/>
      <geom name="cart" type="box" size="0.2 0.1 0.05" mass="1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 1" size="0.03" mass="0.1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="push" joint="slider" gear="10" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
