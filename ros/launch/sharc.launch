<!-- sharc_node on a robot driven through iiwa_stack (or on sharc_sim_node: see sim.launch).
     Needs ROS_PACKAGE_PATH to contain <build>/ros_package (docs/ROS.md). -->
<launch>
  <!-- The YAML document the CLI uses, and a ROS overlay merged over it (its `ros:` section). -->
  <arg name="config" default="$(find sharc)/config/default.yaml"/>
  <arg name="overlay" default="$(find sharc)/config/ros.yaml"/>
  <!-- Intention classifier (sharc-mlp JSON); empty: no intention estimation, targets only by
       ~select_target. -->
  <arg name="model" default=""/>
  <!-- The learned places: loaded at start when the file exists, written by ~save_targets (docs/ROS.md). -->
  <arg name="targets_file" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag_prefix" default="sharc"/>
  <!-- A guided recording (docs/ROS.md, "Record your operators, train, deploy"): the protocol file and
       the directory to write; empty protocol: no recorder. -->
  <arg name="record_protocol" default=""/>
  <arg name="record_dir" default=""/>

  <node pkg="sharc" type="sharc_node" name="sharc" output="screen" required="true">
    <param name="config" value="$(arg config)"/>
    <param name="overlay" value="$(arg overlay)"/>
    <param name="model" value="$(arg model)"/>
    <param name="targets_file" value="$(arg targets_file)"/>
    <param name="record_protocol" value="$(arg record_protocol)"/>
    <param name="record_dir" value="$(arg record_dir)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find sharc)/rviz/sharc.rviz"/>

  <!-- The session as a bag: robot state and command, the controller's status and markers. -->
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" output="screen"
        args="-o $(arg bag_prefix) /iiwa/state/CartesianPose /iiwa/state/CartesianWrench
              /iiwa/command/CartesianPose /sharc/status /sharc/posteriors /sharc/force
              /sharc/selected_target /sharc/markers /sharc/candidates /sharc_sim/hand_wrench /sharc_sim/status"/>
</launch>
