<?xml version="1.0"?>
<package format="2">
  <name>sharc</name>
  <version>0.1.0</version>
  <description>
    Shared admittance control for human-robot co-manipulation with operator intention estimation
    (Cacace, Finzi, Lippiello, ICINCO 2018): sharc_node drives a KUKA LBR iiwa through iiwa_stack's
    Cartesian pose/wrench topics; sharc_sim_node simulates the robot and the operator behind them.
  </description>
  <maintainer email="sharc@example.invalid">sharc developers</maintainer>
  <license>see the sharc repository</license>

  <!-- Built with plain CMake from the sharc source tree (see docs/ROS.md), not with catkin. -->
  <buildtool_depend>cmake</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_srvs</depend>
  <depend>visualization_msgs</depend>
  <build_depend>eigen</build_depend>
  <build_depend>yaml-cpp</build_depend>
  <build_depend>nlohmann-json</build_depend>
  <build_depend>mujoco</build_depend>

  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
