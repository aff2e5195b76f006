<!-- Meta-world v2 Sawyer scene, shared top-level settings (spec/metaworld-figures.md §2.1). Written for this project
     from the published figures; no file of the original is used. -->
<mujoco>
  <include file="common_visual.xml"/>
  <!-- Bodies without an explicit inertial get mass only from the collision geoms. The original puts them in groups
       4-5 with visual meshes in group 1; our collision primitives are also what is drawn, so they are in group 2
       (drawn by default) and the mass range starts there. Visual-only geoms (group 1) stay massless. -->
  <compiler angle="radian" inertiafromgeom="auto" inertiagrouprange="2 5"/>
  <option timestep="0.0025" iterations="50" tolerance="1e-10" solver="Newton" jacobian="dense" cone="elliptic"
          integrator="Euler" gravity="0 0 -9.81"/>
  <!-- userdata: the task's episode bookkeeping (previous observation frame, init TCP, placements), so that
       save/restore of mjData carries it (src/tasks/metaworld_task.h lists the layout). -->
  <size nuserdata="40" njmax="1000" nconmax="200"/>
  <statistic extent="1.5" center="0 0.6 0.2"/>
  <asset>
    <material name="table" rgba=".55 .45 .35 1"/>
    <material name="arm" rgba=".6 .1 .1 1"/>
    <material name="metal" rgba=".3 .3 .3 1"/>
    <material name="object" rgba=".2 .5 .8 1"/>
    <material name="handle" rgba=".9 .8 .2 1"/>
  </asset>
  <default>
    <geom friction="1 0.005 0.0001"/>
    <!-- Arm links: seen, never touching anything. -->
    <default class="arm_visual">
      <geom contype="0" conaffinity="0" group="1" type="capsule" material="arm"/>
      <joint type="hinge" axis="0 0 1" damping="10" armature="0.001" limited="true" stiffness="0" frictionloss="0"/>
    </default>
    <!-- Object collision class (hmr_col, dl_col, buttonbox_col, drawer_col, window_col in the original). -->
    <default class="obj_col">
      <geom contype="1" conaffinity="1" condim="3" solimp="0.99 0.99 0.01" solref="0.01 1" group="2"
            material="object"/>
    </default>
    <!-- Object joints (each object's *_base class). -->
    <default class="obj_joint">
      <joint armature="0.001" damping="2" limited="true"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
    <default class="static_col">
      <geom contype="0" conaffinity="1" condim="3" material="table"/>
    </default>
  </default>
</mujoco>
