<!-- Meta-world button-press-v2 (spec §4.3): a box with a button sliding along +y when pressed. The joint limit
     keeps MuJoCo's default soft constraint: success needs the button pressed 1.3 cm beyond it. -->
<mujoco model="mw-button-press">
  <include file="mw_options.xml"/>
  <worldbody>
    <include file="mw_table.xml"/>
    <include file="mw_sawyer.xml"/>
    <body name="box" pos="0 0.9 0.12">
      <geom class="obj_col" type="box" name="box_top" pos="0 0.012 0.072" size="0.12 0.102 0.048"/>
      <geom class="obj_col" type="box" name="box_bottom" pos="0 0.012 -0.072" size="0.12 0.102 0.048"/>
      <geom class="obj_col" type="box" name="box_left" pos="-0.073 0.012 0" size="0.047 0.102 0.024"/>
      <geom class="obj_col" type="box" name="box_right" pos="0.073 0.012 0" size="0.047 0.102 0.024"/>
      <site name="buttonStart" pos="0 -0.1935 0" size="0.005" group="3"/>
      <site name="hole" pos="0 -0.1 0" size="0.005" group="3"/>
      <body name="button" pos="0 0 0">
        <inertial pos="0 -0.1935 0" mass="0.01" diaginertia="0.001 0.001 0.001"/>
        <joint name="btnbox_joint" class="obj_joint" type="slide" axis="0 -1 0" range="-0.06 0" stiffness="0.5"
               springref="0.5" damping="1"/>
        <geom class="obj_col" type="cylinder" name="button_rod" fromto="0 -0.167 0 0 -0.089 0" size="0.021"/>
        <geom class="obj_col" type="cylinder" name="button_collar" fromto="0 -0.174 0 0 -0.158 0" size="0.026"/>
        <geom class="obj_col" type="cylinder" name="button_cap" fromto="0 -0.194 0 0 -0.172 0" size="0.043"
              rgba=".8 .1 .1 1"/>
      </body>
    </body>
    <site name="goal" pos="0 0.8 0.12" size="0.02" rgba="0 0.8 0 0.5" group="3"/>
  </worldbody>
  <include file="mw_control.xml"/>
</mujoco>
