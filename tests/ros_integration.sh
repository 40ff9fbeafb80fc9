#!/usr/bin/env bash
# End-to-end test of the ROS adapters: a private roscore on a free local port, sharc_sim_node and
# sharc_node started through roslaunch (sim.launch, so the package lookup and launch files are tested
# too), and tests/ros_integration.py checking the session. Every process started here is stopped on
# exit; the whole run is bounded (about 30 s, hard limit 90 s).
#   usage: ros_integration.sh <dir containing the sharc package> [plant]
set -euo pipefail

package_parent=$1
plant=${2:-ideal}
here=$(cd "$(dirname "$0")" && pwd)
python=/usr/bin/python3  # Debian's interpreter: rospy and the message modules live in its dist-packages

work=$(mktemp -d /tmp/sharc_ros_test.XXXXXX)
export ROS_HOME=$work/ros_home
export ROS_LOG_DIR=$work/log
export ROS_HOSTNAME=127.0.0.1
unset ROS_IP
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
port=$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port
export ROS_PACKAGE_PATH=$package_parent${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}

pids=()
status=1
cleanup() {
  # SIGINT first (roslaunch stops its nodes on it), then SIGKILL whatever is left.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -INT "${pids[i]}" 2>/dev/null || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  if [ "$status" != 0 ]; then
    echo "---- roslaunch output (last 40 lines) ----"
    tail -n 40 "$work/launch.log" 2>/dev/null || true
    echo "---- roscore output (last 10 lines) ----"
    tail -n 10 "$work/roscore.log" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# setsid: each group (roscore + rosmaster + rosout; roslaunch + nodes) is its own session, so the
# test's own signals do not reach them twice; they are stopped by pid above.
setsid roscore -p "$port" >"$work/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 150); do
  "$python" -c "import rosgraph.masterapi as m, sys; sys.exit(0 if m.is_online() else 1)" 2>/dev/null && break
  sleep 0.1
done
"$python" -c "import rosgraph.masterapi as m, sys; sys.exit(0 if m.is_online() else 1)" ||
  { echo "roscore did not come up on port $port"; exit 1; }

setsid roslaunch --wait sharc sim.launch plant:="$plant" operator_target:=1 operator_start_delay:=-1 \
  >"$work/launch.log" 2>&1 &
pids+=($!)

set +e
timeout 80 "$python" "$here/ros_integration.py" --target 1 --rate 100 --watchdog 0.1 --plant "$plant"
status=$?
set -e
exit $status
