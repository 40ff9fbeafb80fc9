#!/usr/bin/env bash
# Live tuning and learned targets on a running session: a private roscore on a free local port, then
# tests/ros_live.py, which starts sharc_sim_node (ideal plant) and sharc_node twice and checks the
# dynamic_reconfigure path and the target services. Every process started here is stopped on exit.
#   usage: ros_live.sh <sharc_node> <sharc_sim_node> <source dir>
set -euo pipefail

node=$1
sim=$2
src=$3
here=$(cd "$(dirname "$0")" && pwd)
python=/usr/bin/python3  # Debian's interpreter: rospy, dynamic_reconfigure and the messages live there

work=$(mktemp -d /tmp/sharc_ros_live.XXXXXX)
export ROS_HOME=$work/ros_home
export ROS_LOG_DIR=$work/log
export ROS_HOSTNAME=127.0.0.1
unset ROS_IP
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
port=$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port

pids=()
status=1
cleanup() {
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -INT "${pids[i]}" 2>/dev/null || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  if [ "$status" != 0 ]; then
    for f in "$work"/*.log; do
      [ -f "$f" ] || continue
      echo "---- $(basename "$f") (last 20 lines) ----"
      tail -n 20 "$f"
    done
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

setsid roscore -p "$port" >"$work/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 150); do
  "$python" -c "import rosgraph.masterapi as m, sys; sys.exit(0 if m.is_online() else 1)" 2>/dev/null && break
  sleep 0.1
done
"$python" -c "import rosgraph.masterapi as m, sys; sys.exit(0 if m.is_online() else 1)" ||
  { echo "roscore did not come up on port $port"; exit 1; }

set +e
timeout 200 "$python" "$here/ros_live.py" --node "$node" --sim "$sim" --config "$src/config/default.yaml" \
  --overlay "$here/ros_live.yaml" --model "$src/ros/config/rule_model.json" --workdir "$work"
status=$?
set -e
exit $status
