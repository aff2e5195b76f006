<!-- Meta-world hammer-v2 (spec §4.1): a free hammer and a wooden block with a nail sliding along +y. Primitive
     geoms of the spec's sizes and masses stand in for the original meshes. -->
<mujoco model="mw-hammer">
  <include file="mw_options.xml"/>
  <worldbody>
    <include file="mw_table.xml"/>
    <include file="mw_sawyer.xml"/>
    <body name="hammer" pos="0 0.6 0.02">
      <freejoint name="hammer_joint"/>
      <geom class="obj_col" type="capsule" name="hammer_handle" fromto="-0.14 0 0 0.14 0 0" size="0.02" mass="0.1"
            material="handle"/>
      <geom class="obj_col" type="cylinder" name="hammer_head" fromto="0.135 0 0 0.185 0 0" size="0.026" mass="0.2"
            material="metal"/>
      <geom class="obj_col" type="cylinder" name="hammer_neck_l" fromto="0.16 0.011 0 0.16 0.041 0" size="0.02"
            mass="0.1" material="metal"/>
      <geom class="obj_col" type="cylinder" name="hammer_neck_r" fromto="0.16 -0.011 0 0.16 -0.041 0" size="0.02"
            mass="0.1" material="metal"/>
      <geom class="obj_col" type="cylinder" name="hammer_face_l" fromto="0.16 0.04 0 0.16 0.072 0" size="0.038"
            mass="0.3" material="metal"/>
      <geom class="obj_col" type="cylinder" name="hammer_face_r" fromto="0.16 -0.04 0 0.16 -0.072 0" size="0.038"
            mass="0.3" material="metal"/>
    </body>
    <body name="box" pos="0.24 0.85 0">
      <geom class="obj_col" type="box" name="block_lower" pos="0 0 0.048" size="0.1 0.1 0.048" rgba=".6 .45 .3 1"/>
      <geom class="obj_col" type="box" name="block_upper" pos="0 0 0.172" size="0.1 0.1 0.048" rgba=".6 .45 .3 1"/>
      <geom class="obj_col" type="box" name="block_bar_l" pos="-0.058 0 0.11" size="0.042 0.1 0.014"
            rgba=".6 .45 .3 1"/>
      <geom class="obj_col" type="box" name="block_bar_r" pos="0.058 0 0.11" size="0.042 0.1 0.014"
            rgba=".6 .45 .3 1"/>
      <site name="nailHead" pos="0 -0.215 0.11" size="0.005" group="3"/>
      <body name="nail_link" pos="0 -0.21 0.11">
        <joint name="NailSlideJoint" class="obj_joint" type="slide" axis="0 1 0" range="0 0.1"/>
        <geom class="obj_col" type="cylinder" name="nail_head" fromto="0 -0.009 0 0 0.009 0" size="0.03" mass="0.0486"
              material="metal"/>
        <geom class="obj_col" type="cylinder" name="nail_shaft" fromto="0 -0.003 0 0 0.117 0" size="0.01" mass="0.04"
              material="metal"/>
      </body>
    </body>
    <site name="goal" pos="0.24 0.74 0.11" size="0.02" rgba="0 0.8 0 0.5" group="3"/>
  </worldbody>
  <include file="mw_control.xml"/>
</mujoco>
