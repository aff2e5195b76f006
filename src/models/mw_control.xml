<!-- Weld of the hand to the mocap body and the two finger servos (spec §2.4-2.5). Included at top level.
     The weld's relative pose is overwritten with identity at load (src/tasks/metaworld_task.cpp). -->
<mujoco>
  <equality>
    <weld name="mocap_weld" body1="mocap" body2="hand" solref="0.02 1" solimp="0.9 0.95 0.001"/>
  </equality>
  <actuator>
    <position name="r_close" joint="r_close" kp="400" ctrlrange="-1 1" ctrllimited="true"/>
    <position name="l_close" joint="l_close" kp="400" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
