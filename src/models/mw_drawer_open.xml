<!-- Meta-world drawer-open-v2 (spec §4.5): a static case and a drawer sliding out along -y, pulled by its handle.
     The soft default joint limit matters: success sits exactly at the limit. -->
<mujoco model="mw-drawer-open">
  <include file="mw_options.xml"/>
  <worldbody>
    <include file="mw_table.xml"/>
    <include file="mw_sawyer.xml"/>
    <body name="drawer" pos="0 0.9 0">
      <body name="drawercase_link" pos="0 0 0.084">
        <geom class="obj_col" type="box" name="case_left" pos="-0.11 0 0" size="0.008 0.1 0.084"/>
        <geom class="obj_col" type="box" name="case_right" pos="0.11 0 0" size="0.008 0.1 0.084"/>
        <geom class="obj_col" type="box" name="case_top" pos="0 0 0.076" size="0.118 0.1 0.008"/>
        <geom class="obj_col" type="box" name="case_bottom" pos="0 0 -0.076" size="0.118 0.1 0.008"/>
        <geom class="obj_col" type="box" name="case_back" pos="0 0.092 0" size="0.118 0.008 0.084"/>
        <body name="drawer_link" pos="0 -0.01 0.006">
          <joint name="goal_slidey" class="obj_joint" type="slide" axis="0 1 0" range="-0.16 0"/>
          <geom class="obj_col" type="box" name="drawer_bottom" pos="0 0 -0.052" size="0.1 0.09 0.008" mass="0.04"/>
          <geom class="obj_col" type="box" name="drawer_front" pos="0 -0.082 0" size="0.1 0.008 0.06" mass="0.04"/>
          <geom class="obj_col" type="box" name="drawer_back" pos="0 0.082 0" size="0.1 0.008 0.06" mass="0.04"/>
          <geom class="obj_col" type="box" name="drawer_left" pos="-0.092 0 0" size="0.008 0.09 0.06" mass="0.04"/>
          <geom class="obj_col" type="box" name="drawer_right" pos="0.092 0 0" size="0.008 0.09 0.06" mass="0.04"/>
          <geom class="obj_col" type="capsule" name="handle_left" fromto="-0.05 -0.15 0 -0.05 -0.09 0" size="0.009"
                mass="0.06" material="handle"/>
          <geom class="obj_col" type="capsule" name="handle_right" fromto="0.05 -0.15 0 0.05 -0.09 0" size="0.009"
                mass="0.06" material="handle"/>
          <geom class="obj_col" type="capsule" name="handle_bar" fromto="-0.05 -0.15 0 0.05 -0.15 0" size="0.009"
                mass="0.06" material="handle"/>
        </body>
      </body>
    </body>
    <site name="goal" pos="0 0.54 0.09" size="0.02" rgba="0 0.8 0 0.5" group="3"/>
  </worldbody>
  <include file="mw_control.xml"/>
</mujoco>
