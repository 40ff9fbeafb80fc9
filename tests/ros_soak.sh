#!/usr/bin/env bash
# Soak of sharc_node + sharc_sim_node under a steady mix of faults (tests/ros_soak.py relays the
# simulator's state topics to the node and injects the faults; the command topic goes straight from
# the node to the simulator). A private roscore on a free local port; every process started here is
# stopped on exit.
#   usage: ros_soak.sh <bin dir with sharc_node, sharc_sim_node> <source dir> [seconds] [plant] [extra args]
#   e.g.   scripts/ros_soak.sh (10 minutes, figures gated) or ctest -R ros_soak (60 s)
set -euo pipefail
source "$(dirname "$0")/ros_private_master.sh"

bin=$1
src=$2
seconds=${3:-60}
plant=${4:-ideal}
shift $(( $# < 4 ? $# : 4 ))

ros_private_master sharc_ros_soak

ros_on_failure() {
  for f in "$work"/node.log "$work"/sim.log; do
    echo "---- $(basename "$f") (last 20 lines) ----"
    tail -n 20 "$f" 2>/dev/null || true
  done
}

ros_start_roscore

config=$src/config/default.yaml
overlay=$src/ros/config/sim.yaml
# The simulator publishes its state on /soak/raw/... (remapped); the soak relays it to /iiwa/state/...
setsid "$bin/sharc_sim_node" __name:=sharc_sim _config:="$config" _overlay:="$overlay" _plant:="$plant" \
  _operator_target:=1 _operator_start_delay:=-1.0 _rt_priority:=60 \
  /iiwa/state/CartesianPose:=/soak/raw/pose /iiwa/state/CartesianWrench:=/soak/raw/wrench \
  >"$work/sim.log" 2>&1 &
pids+=($!)
setsid "$bin/sharc_node" __name:=sharc _config:="$config" _overlay:="$overlay" \
  _model:="$src/ros/config/rule_model.json" >"$work/node.log" 2>&1 &
node_pid=$!
pids+=($node_pid)

# Where permitted the soak's relay runs at SCHED_FIFO 20 (below the node's loop), else at a higher
# CFS share, else as it is (as tests/ros_hardening.sh).
nice=()
if chrt -f 20 true 2>/dev/null; then
  nice=(chrt -f 20)
elif nice -n -10 true 2>/dev/null; then
  nice=(nice -n -10)
fi
warmup=$(( seconds >= 300 ? 60 : 15 ))
set +e
timeout $(( seconds + 180 )) "${nice[@]}" "$python" "$(cd "$(dirname "$0")" && pwd)/ros_soak.py" \
  --duration "$seconds" --warmup "$warmup" --config "$config" --rate 100 --node-pid "$node_pid" "$@"
status=$?
set -e
if [ "$status" != 0 ]; then
  for p in "${pids[@]}"; do
    kill -0 "$p" 2>/dev/null && echo "pid $p alive: $(tr '\0' ' ' < /proc/$p/cmdline | cut -c1-60)" ||
      echo "pid $p is gone"
  done
fi
exit $status
