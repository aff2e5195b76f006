<!-- Meta-world window-open-v2 (spec §4.6): a window frame with a pane sliding along +x. Primitive geoms stand in
     for the original meshes; sizes and masses are the spec's. The reset moves the frame (body pos). -->
<mujoco model="mw-window-open">
  <include file="mw_options.xml"/>
  <worldbody>
    <include file="mw_table.xml"/>
    <include file="mw_sawyer.xml"/>
    <body name="window" pos="0 0.785 0.202">
      <geom class="obj_col" type="box" name="window_post_l" pos="-0.216 0 0" size="0.012 0.03 0.178"/>
      <geom class="obj_col" type="box" name="window_post_r" pos="0.216 0 0" size="0.012 0.03 0.178"/>
      <geom class="obj_col" type="box" name="window_rail_top" pos="0 0 0.166" size="0.228 0.03 0.012"/>
      <geom class="obj_col" type="box" name="window_rail_bottom" pos="0 0 -0.166" size="0.228 0.03 0.012"/>
      <geom class="obj_col" type="box" name="window_base" pos="0 0 -0.192" size="0.25 0.06 0.01"/>
      <body name="windowb_a" pos="0 0 0">
        <joint name="window_slide" class="obj_joint" type="slide" axis="1 0 0" range="0 0.2"/>
        <geom class="obj_col" type="box" name="pane_a" pos="-0.1 -0.013 0" size="0.1 0.012 0.15" mass="0.5"
              rgba=".6 .8 .9 .6"/>
        <geom class="obj_col" type="capsule" name="window_handle" pos="-0.014 -0.095 0" size="0.008 0.045"
              mass="0.0578" material="handle"/>
        <geom class="obj_col" type="capsule" name="window_handle_top" fromto="-0.014 -0.095 0.045 -0.014 -0.025 0.045"
              size="0.008" mass="0.04" material="handle"/>
        <geom class="obj_col" type="capsule" name="window_handle_bottom"
              fromto="-0.014 -0.095 -0.045 -0.014 -0.025 -0.045" size="0.008" mass="0.04" material="handle"/>
        <site name="handleOpenStart" pos="-0.04 -0.095 0" size="0.01" rgba="0 1 1 1" group="3"/>
      </body>
      <body name="windowb_b" pos="0.1 0.013 0">
        <geom class="obj_col" type="box" name="pane_b" pos="0 0 0" size="0.1 0.012 0.15" rgba=".6 .8 .9 .6"/>
      </body>
    </body>
    <site name="goal" pos="0.1 0.785 0.16" size="0.02" rgba="0 0.8 0 0.5" group="3"/>
  </worldbody>
  <include file="mw_control.xml"/>
</mujoco>
