<!-- quadruped-run: floor half-size 100 = time limit 20 s x desired speed 5 m/s (as DMControl).
     Same body, actuators and sensors as the other variant (quadruped_common.xml, quadruped_body.xml); no walls, ball,
     target, terrain or rangefinders. -->
<mujoco model="quadruped">
  <include file="quadruped_common.xml"/>
  <worldbody>
    <geom name="floor" type="plane" size="100 100 0.5" material="floor_grid"/>
    <include file="quadruped_body.xml"/>
  </worldbody>
</mujoco>
