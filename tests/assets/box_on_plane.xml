<!-- A 2 kg box resting on a plane: the reference scene for the wrapper's physics checks.
     Box half-sizes 0.1 m, so at rest its centre is 0.1 m above the plane. -->
<mujoco model="box_on_plane">
  <option timestep="0.002" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="box" pos="0 0 0.1">
      <freejoint name="root"/>
      <geom name="box_geom" type="box" size="0.1 0.1 0.1" mass="2"/>
    </body>
    <body name="ball" pos="1 0 3">
      <freejoint name="ball_root"/>
      <geom name="ball_geom" type="sphere" size="0.05" mass="0.5" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
