<!-- The whole loop on one machine: sharc_sim_node (simulated iiwa + simulated operator) behind
     iiwa_stack's topics, and sharc_node controlling it. docs/ROS.md explains the arguments. -->
<launch>
  <arg name="plant" default="mujoco"/>                  <!-- mujoco | ideal -->
  <!-- The robot's interface: none | iiwa_stack (the real arm's delay and ripple); "": the
       configuration's interface section. -->
  <arg name="interface" default=""/>
  <!-- Where the simulated operator heads: an index into targets.candidates, or [x, y, z] [m]. -->
  <arg name="operator_target" default="0"/>
  <!-- Seconds after the first command before the hand grabs the handle; < 0: only on the
       ~operator_enabled service. -->
  <arg name="operator_start_delay" default="3.0"/>
  <arg name="config" default="$(find sharc)/config/default.yaml"/>
  <arg name="overlay" default="$(find sharc)/config/sim.yaml"/>
  <arg name="model" default="$(find sharc)/config/rule_model.json"/>
  <arg name="targets_file" default=""/>
  <arg name="sim_rt_priority" default="60"/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag_prefix" default="sharc_sim"/>
  <!-- A guided recording: the simulated operator acts out the protocol's steps (docs/ROS.md). -->
  <arg name="record_protocol" default=""/>
  <arg name="record_dir" default=""/>
  <!-- The simulated user: an index into the documented population (seeded by operator_seed); -1: the
       median user. -->
  <arg name="operator_user" default="-1"/>
  <arg name="operator_seed" default="1"/>

  <node pkg="sharc" type="sharc_sim_node" name="sharc_sim" output="screen" required="true">
    <param name="config" value="$(arg config)"/>
    <param name="overlay" value="$(arg overlay)"/>
    <param name="plant" value="$(arg plant)"/>
    <param name="interface" value="$(arg interface)"/>
    <!-- rosparam, not param: the value is YAML (an integer or a list). -->
    <rosparam param="operator_target" subst_value="true">$(arg operator_target)</rosparam>
    <param name="operator_start_delay" value="$(arg operator_start_delay)"/>
    <param name="operator_user" value="$(arg operator_user)"/>
    <param name="operator_seed" value="$(arg operator_seed)"/>
    <param name="physics_rate" value="1000.0"/>
    <param name="state_rate" value="200.0"/>
    <!-- SCHED_FIFO for the physics (a warning where not permitted), below sharc_node's 80. -->
    <param name="rt_priority" value="$(arg sim_rt_priority)"/>
  </node>

  <include file="$(find sharc)/launch/sharc.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="overlay" value="$(arg overlay)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="targets_file" value="$(arg targets_file)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag_prefix" value="$(arg bag_prefix)"/>
    <arg name="record_protocol" value="$(arg record_protocol)"/>
    <arg name="record_dir" value="$(arg record_dir)"/>
  </include>
</launch>
