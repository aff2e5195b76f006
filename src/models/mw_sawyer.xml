<!-- The Sawyer arm, its two-finger gripper and the mocap target (spec §2.3-2.5). Included inside <worldbody>.
     The original's link meshes are replaced by visual capsules; the masses are the spec's, the inertia tensors are
     approximations of ours (the original's are not transcribed in the spec). Only the gripper collides. -->
<mujoco>
  <light name="top" pos="0 0.6 2" dir="0 0 -1" directional="true"/>
  <!-- The renderer's default camera: front right, looking at the workspace, gripper and objects large. -->
  <camera name="side" pos="0.9 0.15 0.7" xyaxes="0.4857 0.8742 0 -0.4402 0.2446 0.8641" fovy="45"/>
  <camera name="front" pos="0 1.6 0.7" xyaxes="-1 0 0 0 -0.5 0.87" fovy="50"/>
  <body name="base" pos="0 0 0">
    <geom class="arm_visual" type="cylinder" size="0.09 0.05" pos="0 0 0.05"/>
    <body name="right_arm_base_link" pos="0 0 0">
      <inertial pos="0 0 0.05" mass="2.0687" diaginertia="0.0067 0.0067 0.0082"/>
      <body name="right_l0" pos="0 0 0.08">
        <inertial pos="0.024 0.01 0.11" mass="5.3213" diaginertia="0.053 0.047 0.024"/>
        <joint name="right_j0" class="arm_visual" range="-3.0503 3.0503"/>
        <geom class="arm_visual" fromto="0 0 0 0.081 0.05 0.237" size="0.07"/>
        <body name="head" pos="0 0 0.2965">
          <inertial pos="0 0 0.05" mass="1.5795" diaginertia="0.012 0.011 0.005"/>
          <geom class="arm_visual" type="box" size="0.06 0.1 0.08" pos="0 0 0.08" material="metal"/>
        </body>
        <body name="right_l1" pos="0.081 0.05 0.237" quat="0.5 -0.5 0.5 0.5">
          <inertial pos="0 -0.07 0.07" mass="4.505" diaginertia="0.022 0.021 0.013"/>
          <joint name="right_j1" class="arm_visual" range="-3.8 -0.5"/>
          <geom class="arm_visual" fromto="0 0 0 0 -0.14 0.1425" size="0.065"/>
          <body name="right_l2" pos="0 -0.14 0.1425" quat="0.70710678 0.70710678 0 0">
            <inertial pos="0 -0.02 0.13" mass="1.745" diaginertia="0.026 0.025 0.0028"/>
            <joint name="right_j2" class="arm_visual" range="-3.0426 3.0426"/>
            <geom class="arm_visual" fromto="0 0 0 0 -0.042 0.26" size="0.055"/>
            <body name="right_l3" pos="0 -0.042 0.26" quat="0.70710678 -0.70710678 0 0">
              <inertial pos="0 -0.06 -0.06" mass="2.5097" diaginertia="0.010 0.0097 0.0037"/>
              <joint name="right_j3" class="arm_visual" range="-3.0439 3.0439"/>
              <geom class="arm_visual" fromto="0 0 0 0 -0.125 -0.1265" size="0.055"/>
              <body name="right_l4" pos="0 -0.125 -0.1265" quat="0.70710678 0.70710678 0 0">
                <inertial pos="0 0.015 0.14" mass="1.1136" diaginertia="0.014 0.014 0.0013"/>
                <joint name="right_j4" class="arm_visual" range="-2.9761 2.9761"/>
                <geom class="arm_visual" fromto="0 0 0 0 0.031 0.275" size="0.045"/>
                <body name="right_l5" pos="0 0.031 0.275" quat="0.70710678 -0.70710678 0 0">
                  <inertial pos="0 -0.05 0.05" mass="1.5625" diaginertia="0.0047 0.0046 0.0013"/>
                  <joint name="right_j5" class="arm_visual" range="-2.9761 2.9761"/>
                  <geom class="arm_visual" fromto="0 0 0 0 -0.11 0.1053" size="0.045"/>
                  <body name="right_l6" pos="0 -0.11 0.1053" quat="0.0616248 0.06163 -0.704416 0.704416">
                    <inertial pos="0 0 0.01" mass="0.3292" diaginertia="0.00032 0.00031 0.00054"/>
                    <joint name="right_j6" class="arm_visual" range="-4.7124 4.7124"/>
                    <geom class="arm_visual" type="cylinder" size="0.04 0.0125" pos="0 0 0.0125" material="metal"/>
                    <body name="right_hand" pos="0 0 0.0245" quat="0.70710678 0 0 0.70710678">
                      <inertial pos="0 0 0" mass="1e-8" diaginertia="1e-8 1e-8 1e-8"/>
                      <!-- Gripper base: a box over the original mesh's bounding box (spec §2.3). -->
                      <geom name="gripper_base" type="box" pos="0.009 0 0.0545" size="0.033 0.053 0.0265"
                            contype="1" conaffinity="1" condim="3" group="1" material="metal"/>
                      <geom class="arm_visual" type="cylinder" size="0.03 0.014" pos="0 0 0.014" material="metal"/>
                      <body name="hand" pos="0 0 0.12" quat="-1 0 1 0">
                        <site name="endEffector" pos="0.04 0 0" size="0.005" group="3"/>
                        <body name="rightclaw" pos="0 -0.05 0">
                          <joint name="r_close" type="slide" axis="0 1 0" range="0 0.04" armature="100"
                                 damping="1000" limited="true"/>
                          <geom name="rightclaw_it" type="box" size="0.045 0.003 0.015" contype="1" conaffinity="1"
                                condim="4" margin="0.001" solimp="0.8 0.9 0.01" solref="0.02 1" group="2"
                                material="metal"/>
                          <site name="rightEndEffector" pos="0.045 0 0" size="0.005" rgba="1 0 0 1" group="3"/>
                          <body name="rightpad" pos="0 0.003 0">
                            <geom name="rightpad_geom" type="box" size="0.045 0.003 0.015" contype="1"
                                  conaffinity="1" condim="4" margin="0.001" solimp="0.95 0.99 0.01"
                                  solref="0.01 1" friction="2 0.1 0.002" group="1" material="metal"/>
                          </body>
                        </body>
                        <body name="leftclaw" pos="0 0.05 0">
                          <joint name="l_close" type="slide" axis="0 1 0" range="-0.03 0" armature="100"
                                 damping="1000" limited="true"/>
                          <geom name="leftclaw_it" type="box" size="0.045 0.003 0.015" contype="1" conaffinity="1"
                                condim="4" margin="0.001" solimp="0.8 0.9 0.01" solref="0.02 1" group="2"
                                material="metal"/>
                          <site name="leftEndEffector" pos="0.045 0 0" size="0.005" rgba="0 1 0 1" group="3"/>
                          <body name="leftpad" pos="0 -0.003 0">
                            <geom name="leftpad_geom" type="box" size="0.045 0.003 0.015" contype="1"
                                  conaffinity="1" condim="4" margin="0.001" solimp="0.95 0.99 0.01"
                                  solref="0.01 1" friction="2 0.1 0.002" group="1" material="metal"/>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
  <!-- The mocap target the hand is welded to; the action moves it (spec §2.5). -->
  <body name="mocap" mocap="true" pos="0 0 0">
    <geom class="visual" type="box" size="0.005 0.005 0.005" rgba="0.8 0.2 0.2 0.3"/>
  </body>
</mujoco>
