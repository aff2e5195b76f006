<!-- Meta-world's basic scene (spec §2.2): table with its top at z = 0, retaining walls, floor. Included inside
     <worldbody>. -->
<mujoco>
  <geom name="floor" type="plane" pos="0 0 -0.913" size="3 3 0.1" material="grid" contype="0" conaffinity="1"/>
  <geom name="table" class="static_col" type="box" pos="0 0.6 -0.46" size="0.7 0.4 0.46"/>
  <geom name="wall_front" class="static_col" type="box" pos="0 0.21 0.06" size="0.7 0.01 0.06"/>
  <geom name="wall_back" class="static_col" type="box" pos="0 0.99 0.06" size="0.7 0.01 0.06"/>
  <geom name="wall_left" class="static_col" type="box" pos="-0.69 0.6 0.06" size="0.01 0.38 0.06"/>
  <geom name="wall_right" class="static_col" type="box" pos="0.69 0.6 0.06" size="0.01 0.38 0.06"/>
</mujoco>
