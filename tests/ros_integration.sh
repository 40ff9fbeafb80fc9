#!/usr/bin/env bash
# End-to-end test of the ROS adapters: a private roscore on a free local port, sharc_sim_node and
# sharc_node started through roslaunch (sim.launch, so the package lookup and launch files are tested
# too), and tests/ros_integration.py checking the session. Every process started here is stopped on
# exit; the whole run is bounded (about 30 s, hard limit 90 s).
#   usage: ros_integration.sh <dir containing the sharc package> [plant]
set -euo pipefail
source "$(dirname "$0")/ros_private_master.sh"

package_parent=$1
plant=${2:-ideal}
here=$(cd "$(dirname "$0")" && pwd)

ros_private_master sharc_ros_test
export ROS_PACKAGE_PATH=$package_parent${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}

ros_on_failure() {
  echo "---- roslaunch output (last 40 lines) ----"
  tail -n 40 "$work/launch.log" 2>/dev/null || true
  echo "---- roscore output (last 10 lines) ----"
  tail -n 10 "$work/roscore.log" 2>/dev/null || true
}

# setsid: roslaunch and its nodes are their own session as well (the cleanup stops them by pid).
ros_start_roscore

setsid roslaunch --wait sharc sim.launch plant:="$plant" operator_target:=1 operator_start_delay:=-1 \
  >"$work/launch.log" 2>&1 &
pids+=($!)

set +e
timeout 80 "$python" "$here/ros_integration.py" --target 1 --rate 100 --watchdog 0.1 --plant "$plant"
status=$?
set -e
exit $status
