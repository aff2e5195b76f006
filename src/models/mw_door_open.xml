<!-- Meta-world door-open-v2 (spec §4.2): a cabinet whose door leaf swings open about a vertical hinge. Primitive
     geoms stand in for the original meshes; the `handle` geom sits where MuJoCo put the original handle mesh's
     centroid, with that mesh's principal-axes orientation (it is what the observation reads). -->
<mujoco model="mw-door-open">
  <include file="mw_options.xml"/>
  <worldbody>
    <include file="mw_table.xml"/>
    <include file="mw_sawyer.xml"/>
    <body name="door" pos="0 0.9 0.15">
      <geom class="obj_col" type="box" name="cabinet_left" pos="-0.204 0 0" size="0.016 0.105 0.15"/>
      <geom class="obj_col" type="box" name="cabinet_right" pos="0.204 0 0" size="0.016 0.105 0.15"/>
      <geom class="obj_col" type="box" name="cabinet_top" pos="0 0 0.138" size="0.22 0.105 0.012"/>
      <geom class="obj_col" type="box" name="cabinet_bottom" pos="0 0 -0.138" size="0.22 0.105 0.012"/>
      <geom class="obj_col" type="box" name="cabinet_back" pos="0 0.094 0" size="0.22 0.011 0.15"/>
      <body name="door_link" pos="-0.185 -0.1 0">
        <joint name="doorjoint" class="obj_joint" type="hinge" axis="0 0 1" range="-2 0"/>
        <geom class="obj_col" type="box" name="door_panel" pos="0.185 0 0" size="0.18 0.01 0.123" mass="2.0"
              rgba=".5 .35 .25 1"/>
        <geom class="obj_col" type="cylinder" name="handle_base" fromto="0.325 0.006 0 0.325 -0.018 0"
              size="0.028" mass="0.05" material="handle"/>
        <geom class="obj_col" type="cylinder" name="handle_stem" fromto="0.325 -0.018 0 0.325 -0.112 0"
              size="0.013" mass="0.03" material="handle"/>
        <geom class="obj_col" type="cylinder" name="handle_grip" fromto="0.306 -0.12 0 0.456 -0.12 0" size="0.019"
              mass="0.0749" material="handle"/>
        <geom class="obj_col" type="cylinder" name="handle_grip_outer" fromto="0.341 -0.12 0 0.449 -0.12 0"
              size="0.023" mass="0.0749" material="handle"/>
        <geom class="visual" type="box" name="handle" pos="0.37572 -0.10714 0.00004"
              quat="0.1512 0.6908 -0.1506 0.6909" size="0.01 0.01 0.01" rgba="1 0 1 0"/>
      </body>
    </body>
    <site name="goal" pos="-0.2 0.45 0.15" size="0.02" rgba="0 0.8 0 0.5" group="3"/>
  </worldbody>
  <include file="mw_control.xml"/>
</mujoco>
