#!/usr/bin/env bash
# Live tuning and learned targets on a running session: a private roscore on a free local port, then
# tests/ros_live.py, which starts sharc_sim_node (ideal plant) and sharc_node twice and checks the
# dynamic_reconfigure path and the target services. Every process started here is stopped on exit.
#   usage: ros_live.sh <sharc_node> <sharc_sim_node> <source dir>
set -euo pipefail
source "$(dirname "$0")/ros_private_master.sh"

node=$1
sim=$2
src=$3
here=$(cd "$(dirname "$0")" && pwd)

ros_private_master sharc_ros_live

ros_on_failure() {
  for f in "$work"/*.log; do
    [ -f "$f" ] || continue
    echo "---- $(basename "$f") (last 20 lines) ----"
    tail -n 20 "$f"
  done
}

ros_start_roscore

set +e
timeout 200 "$python" "$here/ros_live.py" --node "$node" --sim "$sim" --config "$src/config/default.yaml" \
  --overlay "$here/ros_live.yaml" --model "$src/ros/config/rule_model.json" --workdir "$work"
status=$?
set -e
exit $status
