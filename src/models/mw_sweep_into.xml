<!-- Meta-world sweep-into-v2 (spec §4.4): a table with a hole (scene b: raised blocks around a 16 x 16 cm hole,
     no retaining walls) and a puck to move into it. The puck starts inside the front block, as in the original,
     and the hand reset pushes it out onto the surface. -->
<mujoco model="mw-sweep-into">
  <include file="mw_options.xml"/>
  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -0.913" size="3 3 0.1" material="grid" contype="0" conaffinity="1"/>
    <geom name="table" class="static_col" type="box" pos="0 0.6 -0.46" size="0.7 0.4 0.46"/>
    <geom name="block_left" class="static_col" type="box" pos="-0.39 0.6 0" size="0.31 0.4 0.05"/>
    <geom name="block_right" class="static_col" type="box" pos="0.39 0.6 0" size="0.31 0.4 0.05"/>
    <geom name="block_front" class="static_col" type="box" pos="0 0.48 0" size="0.08 0.28 0.05"/>
    <geom name="block_back" class="static_col" type="box" pos="0 0.96 0" size="0.08 0.04 0.05"/>
    <include file="mw_sawyer.xml"/>
    <body name="obj" pos="0 0.6 0.02">
      <freejoint name="objjoint"/>
      <inertial pos="0 0 0" mass="0.01" diaginertia="100000 100000 100000"/>
      <geom name="puck" class="obj_col" type="box" size="0.02 0.02 0.02" friction="1 0.1 0.002" condim="4"/>
    </body>
    <site name="goal" pos="0 0.84 0.02" size="0.02" rgba="0 0.8 0 0.5" group="3"/>
  </worldbody>
  <include file="mw_control.xml"/>
</mujoco>
