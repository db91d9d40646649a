<mujoco model="malformed">
  <worldbody>
    <body name="oops">
      <geom type="sphere" size="0.1"/>
  </worldbody>
</mujoco>
