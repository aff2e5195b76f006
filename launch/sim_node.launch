<!--
  The simulator node alone, e.g. on another machine than the rest of the graph:
    machine B:  export ROS_MASTER_URI=http://A:11311 ROS_IP=<B>; roslaunch launch/sim_node.launch
    machine A:  export ROS_MASTER_URI=http://A:11311 ROS_IP=<A>; roslaunch launch/experiment.launch sim:=false
  With task empty it serves the task of the run's /surf/config (published by agent_node).
-->
<launch>
  <arg name="task" default="" doc="task to serve; empty: the run's (from /surf/config)" />
  <arg name="respawn" default="true" doc="restart sim_node when it dies: the agent puts the new one into its last state and goes on" />
  <arg name="publish_clock" default="true" doc="false when another node owns /clock (a bag replay)" />
  <node pkg="surf_sim" type="sim_node" name="sim_node" output="screen" respawn="$(arg respawn)" respawn_delay="1">
    <rosparam command="load" file="$(find surf_sim)/config/sim_node.yaml" />
    <param name="task" type="str" value="$(arg task)" />
    <param name="publish_clock" value="$(arg publish_clock)" />
  </node>
</launch>
