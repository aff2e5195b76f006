<!-- Quadruped body tree (torso and four legs), included inside <worldbody> by quadruped.xml and quadruped_run.xml.
     Leg order everywhere: front_left, front_right, back_right, back_left; each leg: yaw and pitch at the hip, knee,
     ankle, and a spherical toe carrying the force/torque site. -->
<mujoco>
  <body name="torso" childclass="body" pos="0 0 0.57">
    <!-- freejoint, not <joint type="free">: ignores the hinge defaults above (limits, damping, armature). -->
    <freejoint name="root"/>
    <!-- The renderer's camera: follows the torso's subtree centre of mass, does not turn with it. -->
    <camera name="side" pos="0 -3 1" xyaxes="1 0 0 0 1 3" mode="trackcom" fovy="45"/>
    <!-- Pixel observations (docs/rendering.md): DMControl's "y" camera (its camera_id 2 for the quadruped, the one
         DrQ-v2 and SURF-pixel use): 4 m to the +y side and 2 m up, looking back and down at the torso. -->
    <camera name="y" pos="0 4 2" xyaxes="-1 0 0 0 -0.5 1" mode="trackcom"/>
    <light name="top" pos="0 0 4" dir="0 0 -1" mode="trackcom" diffuse="0.6 0.6 0.6"/>
    <geom name="eye_r" type="cylinder" size="0.05" fromto="0.1 -0.07 0.12 0.31 -0.07 0.08" mass="0" material="eye"/>
    <site name="pupil_r" type="sphere" size="0.033" pos="0.3 -0.07 0.08" zaxis="1 0 0" group="0" material="eye"/>
    <geom name="eye_l" type="cylinder" size="0.05" fromto="0.1 0.07 0.12 0.31 0.07 0.08" mass="0" material="eye"/>
    <site name="pupil_l" type="sphere" size="0.033" pos="0.3 0.07 0.08" zaxis="1 0 0" group="0" material="eye"/>
    <geom name="torso" type="ellipsoid" size="0.3 0.27 0.2" density="1000"/>
    <site name="torso" size="0.05"/>

    <body name="hip_front_left" pos=".2 .2 0" euler="0 0 45" childclass="hip">
      <joint name="yaw_front_left" class="yaw"/>
      <joint name="pitch_front_left" class="pitch"/>
      <geom name="thigh_front_left"/>
      <body name="knee_front_left" pos="0.3 0 0.11" childclass="knee">
        <joint name="knee_front_left"/>
        <geom name="shin_front_left"/>
        <body name="ankle_front_left" pos="0.25 0 -0.25" childclass="ankle">
          <joint name="ankle_front_left"/>
          <geom name="foot_front_left"/>
          <body name="toe_front_left" pos="0 0 -0.3" childclass="toe">
            <geom name="toe_front_left"/>
            <site name="toe_front_left"/>
          </body>
        </body>
      </body>
    </body>

    <body name="hip_front_right" pos=".2 -.2 0" euler="0 0 -45" childclass="hip">
      <joint name="yaw_front_right" class="yaw"/>
      <joint name="pitch_front_right" class="pitch"/>
      <geom name="thigh_front_right"/>
      <body name="knee_front_right" pos="0.3 0 0.11" childclass="knee">
        <joint name="knee_front_right"/>
        <geom name="shin_front_right"/>
        <body name="ankle_front_right" pos="0.25 0 -0.25" childclass="ankle">
          <joint name="ankle_front_right"/>
          <geom name="foot_front_right"/>
          <body name="toe_front_right" pos="0 0 -0.3" childclass="toe">
            <geom name="toe_front_right"/>
            <site name="toe_front_right"/>
          </body>
        </body>
      </body>
    </body>

    <body name="hip_back_right" pos="-.2 -.2 0" euler="0 0 -135" childclass="hip">
      <joint name="yaw_back_right" class="yaw"/>
      <joint name="pitch_back_right" class="pitch"/>
      <geom name="thigh_back_right"/>
      <body name="knee_back_right" pos="0.3 0 0.11" childclass="knee">
        <joint name="knee_back_right"/>
        <geom name="shin_back_right"/>
        <body name="ankle_back_right" pos="0.25 0 -0.25" childclass="ankle">
          <joint name="ankle_back_right"/>
          <geom name="foot_back_right"/>
          <body name="toe_back_right" pos="0 0 -0.3" childclass="toe">
            <geom name="toe_back_right"/>
            <site name="toe_back_right"/>
          </body>
        </body>
      </body>
    </body>

    <body name="hip_back_left" pos="-.2 .2 0" euler="0 0 135" childclass="hip">
      <joint name="yaw_back_left" class="yaw"/>
      <joint name="pitch_back_left" class="pitch"/>
      <geom name="thigh_back_left"/>
      <body name="knee_back_left" pos="0.3 0 0.11" childclass="knee">
        <joint name="knee_back_left"/>
        <geom name="shin_back_left"/>
        <body name="ankle_back_left" pos="0.25 0 -0.25" childclass="ankle">
          <joint name="ankle_back_left"/>
          <geom name="foot_back_left"/>
          <body name="toe_back_left" pos="0 0 -0.3" childclass="toe">
            <geom name="toe_back_left"/>
            <site name="toe_back_left"/>
          </body>
        </body>
      </body>
    </body>
  </body>
</mujoco>
