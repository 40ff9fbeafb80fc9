#!/usr/bin/env bash
# Hostile-integrator scenarios for sharc_node alone: a private roscore on a free local port,
# then tests/ros_hardening.py, which starts a fresh sharc_node per scenario and plays a scripted robot
# against it. Every process started here is stopped on exit; the run takes about a minute.
#   usage: ros_hardening.sh <sharc_node> <sharc_ros_state_burst> <source dir> [scenario,...]
set -euo pipefail
source "$(dirname "$0")/ros_private_master.sh"

node=$1
burst=$2
src=$3
only=${4:-}
here=$(cd "$(dirname "$0")" && pwd)

ros_private_master sharc_ros_hardening

ros_on_failure() {
  for f in "$work"/sharc_node_*.log; do
    [ -f "$f" ] || continue
    echo "---- $(basename "$f") (last 15 lines) ----"
    tail -n 15 "$f"
  done
}

ros_start_roscore

# The scripted robot must not pause: a 100 ms gap is a watchdog hold the scenarios did not ask for, and
# a busy shared machine makes such gaps. Where permitted (root in CI), the checker, its robots and the
# nodes it starts run at SCHED_FIFO 20 (they sleep most of the time; the kernel keeps 5 % of each CPU
# for other tasks), the node's loop at 80 (ros_hardening.yaml: rt_priority, as in sim.launch); else at
# a higher CFS share, else as they are.
nice=()
if chrt -f 20 true 2>/dev/null; then
  nice=(chrt -f 20)
elif nice -n -10 true 2>/dev/null; then
  nice=(nice -n -10)
fi
set +e
timeout 300 "${nice[@]}" "$python" "$here/ros_hardening.py" --node "$node" --burst "$burst" --config "$src/config/default.yaml" \
  --overlay "$here/ros_hardening.yaml" --overlay-sensor "$here/ros_hardening_sensor.yaml" --logdir "$work" \
  --only "$only"
status=$?
set -e
exit $status
