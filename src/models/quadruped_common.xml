<!-- Quadruped: everything but the world body (options, look, defaults, tendons, equalities, actuators, sensors).
     Included by quadruped.xml (walk) and quadruped_run.xml; written for this project from the DMControl figures
     (spec/dmc-reference-figures.txt, spec/surf.md section 9.5). Angles in degrees (MJCF default). -->
<mujoco>
  <option timestep="0.005"/>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.8 0.8 0.8" specular="0.1 0.1 0.1"/>
    <map znear="0.01"/>
  </visual>

  <asset>
    <texture name="floor_grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.15 0.2"
             width="300" height="300" mark="edge" markrgb="0.2 0.3 0.4"/>
    <material name="floor_grid" texture="floor_grid" texrepeat="1 1" texuniform="true" reflectance="0"/>
    <material name="limb" rgba="0.7 0.5 0.3 1"/>
    <material name="toe" rgba="0.7 0.4 0.2 1"/>
    <material name="eye" rgba="0 0.2 1 1"/>
    <material name="marker" rgba="0.5 0.5 0.5 0.3"/>
  </asset>

  <default>
    <!-- Contact softness of every geom, floor included. -->
    <geom solref="0.01 1" solimp="0.9 0.99 0.003"/>
    <default class="body">
      <!-- Limbs: capsules of density 500; condim 1 here, so a limb-floor contact gets the floor's 3. -->
      <geom type="capsule" size="0.08" condim="1" density="500" material="limb"/>
      <joint type="hinge" limited="true" damping="30" armature="0.01" solimplimit="0 0.99 0.01"/>
      <site group="4" material="marker"/>
      <default class="hip">
        <geom fromto="0 0 0 0.3 0 0.11"/>
        <default class="yaw">
          <joint axis="0 0 1" range="-50 50"/>
        </default>
        <default class="pitch">
          <joint axis="0 1 0" range="-20 60"/>
        </default>
      </default>
      <default class="knee">
        <joint axis="0 1 0" range="-60 50"/>
        <geom size="0.065" fromto="0 0 0 0.25 0 -0.25"/>
      </default>
      <default class="ankle">
        <joint axis="0 1 0" range="-45 55"/>
        <geom size="0.055" fromto="0 0 0 0 0 -0.25"/>
      </default>
      <default class="toe">
        <geom type="sphere" size="0.08" friction="1.5" material="toe"/>
        <site type="sphere" size="0.084"/>
      </default>
    </default>
    <!-- The soft equality that keeps pitch + knee + ankle near zero on each leg. -->
    <default class="coupling">
      <equality solref="0.005 0.5" solimp="0.95 0.99 0.01"/>
    </default>
    <!-- Position servos: act follows ctrl with a 0.1 s first-order filter, force = 1000 act - 1000 length. -->
    <general ctrllimited="true" gainprm="1000" biastype="affine" biasprm="0 -1000" dyntype="filter" dynprm="0.1"/>
    <default class="yaw_servo">
      <general ctrlrange="-1 1"/>
    </default>
    <default class="lift_servo">
      <general ctrlrange="-1 1.1"/>
    </default>
    <default class="extend_servo">
      <general ctrlrange="-0.8 0.8"/>
    </default>
  </default>

  <tendon>
    <fixed name="coupling_front_left">
      <joint joint="pitch_front_left" coef="0.333"/>
      <joint joint="knee_front_left" coef="0.333"/>
      <joint joint="ankle_front_left" coef="0.333"/>
    </fixed>
    <fixed name="coupling_front_right">
      <joint joint="pitch_front_right" coef="0.333"/>
      <joint joint="knee_front_right" coef="0.333"/>
      <joint joint="ankle_front_right" coef="0.333"/>
    </fixed>
    <fixed name="coupling_back_right">
      <joint joint="pitch_back_right" coef="0.333"/>
      <joint joint="knee_back_right" coef="0.333"/>
      <joint joint="ankle_back_right" coef="0.333"/>
    </fixed>
    <fixed name="coupling_back_left">
      <joint joint="pitch_back_left" coef="0.333"/>
      <joint joint="knee_back_left" coef="0.333"/>
      <joint joint="ankle_back_left" coef="0.333"/>
    </fixed>

    <fixed name="extend_front_left">
      <joint joint="pitch_front_left" coef="0.25"/>
      <joint joint="knee_front_left" coef="-0.5"/>
      <joint joint="ankle_front_left" coef="0.25"/>
    </fixed>
    <fixed name="lift_front_left">
      <joint joint="pitch_front_left" coef="0.5"/>
      <joint joint="ankle_front_left" coef="-0.5"/>
    </fixed>
    <fixed name="extend_front_right">
      <joint joint="pitch_front_right" coef="0.25"/>
      <joint joint="knee_front_right" coef="-0.5"/>
      <joint joint="ankle_front_right" coef="0.25"/>
    </fixed>
    <fixed name="lift_front_right">
      <joint joint="pitch_front_right" coef="0.5"/>
      <joint joint="ankle_front_right" coef="-0.5"/>
    </fixed>
    <fixed name="extend_back_right">
      <joint joint="pitch_back_right" coef="0.25"/>
      <joint joint="knee_back_right" coef="-0.5"/>
      <joint joint="ankle_back_right" coef="0.25"/>
    </fixed>
    <fixed name="lift_back_right">
      <joint joint="pitch_back_right" coef="0.5"/>
      <joint joint="ankle_back_right" coef="-0.5"/>
    </fixed>
    <fixed name="extend_back_left">
      <joint joint="pitch_back_left" coef="0.25"/>
      <joint joint="knee_back_left" coef="-0.5"/>
      <joint joint="ankle_back_left" coef="0.25"/>
    </fixed>
    <fixed name="lift_back_left">
      <joint joint="pitch_back_left" coef="0.5"/>
      <joint joint="ankle_back_left" coef="-0.5"/>
    </fixed>
  </tendon>

  <equality>
    <tendon name="coupling_front_left" class="coupling" tendon1="coupling_front_left"/>
    <tendon name="coupling_front_right" class="coupling" tendon1="coupling_front_right"/>
    <tendon name="coupling_back_right" class="coupling" tendon1="coupling_back_right"/>
    <tendon name="coupling_back_left" class="coupling" tendon1="coupling_back_left"/>
  </equality>

  <actuator>
    <general name="yaw_front_left" class="yaw_servo" joint="yaw_front_left"/>
    <general name="lift_front_left" class="lift_servo" tendon="lift_front_left"/>
    <general name="extend_front_left" class="extend_servo" tendon="extend_front_left"/>
    <general name="yaw_front_right" class="yaw_servo" joint="yaw_front_right"/>
    <general name="lift_front_right" class="lift_servo" tendon="lift_front_right"/>
    <general name="extend_front_right" class="extend_servo" tendon="extend_front_right"/>
    <general name="yaw_back_right" class="yaw_servo" joint="yaw_back_right"/>
    <general name="lift_back_right" class="lift_servo" tendon="lift_back_right"/>
    <general name="extend_back_right" class="extend_servo" tendon="extend_back_right"/>
    <general name="yaw_back_left" class="yaw_servo" joint="yaw_back_left"/>
    <general name="lift_back_left" class="lift_servo" tendon="lift_back_left"/>
    <general name="extend_back_left" class="extend_servo" tendon="extend_back_left"/>
  </actuator>

  <sensor>
    <accelerometer name="imu_accel" site="torso"/>
    <gyro name="imu_gyro" site="torso"/>
    <velocimeter name="velocimeter" site="torso"/>
    <force name="force_toe_front_left" site="toe_front_left"/>
    <force name="force_toe_front_right" site="toe_front_right"/>
    <force name="force_toe_back_right" site="toe_back_right"/>
    <force name="force_toe_back_left" site="toe_back_left"/>
    <torque name="torque_toe_front_left" site="toe_front_left"/>
    <torque name="torque_toe_front_right" site="toe_front_right"/>
    <torque name="torque_toe_back_right" site="toe_back_right"/>
    <torque name="torque_toe_back_left" site="toe_back_left"/>
    <subtreecom name="center_of_mass" body="torso"/>
  </sensor>
</mujoco>
