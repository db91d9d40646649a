<!-- The model-swap tests' scene: the robot comes from a subfolder by <include>, the floor has
     no name (a published scene's layout). -->
<mujoco model="bot scene">
  <include file="robot/bot.xml"/>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom type="plane" size="0 0 0.05" rgba="0.3 0.4 0.5 1"/>
  </worldbody>
</mujoco>
