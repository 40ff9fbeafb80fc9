#!/usr/bin/env bash
# Soak of sharc_node + sharc_sim_node under a steady mix of faults (tests/ros_soak.py relays the
# simulator's state topics to the node and injects the faults; the command topic goes straight from
# the node to the simulator). A private roscore on a free local port; every process started here is
# stopped on exit.
#   usage: ros_soak.sh <bin dir with sharc_node, sharc_sim_node> <source dir> [seconds] [plant] [extra args]
#   e.g.   scripts/ros_soak.sh (10 minutes, figures gated) or ctest -R ros_soak (60 s)
set -euo pipefail

bin=$1
src=$2
seconds=${3:-60}
plant=${4:-ideal}
shift $(( $# < 4 ? $# : 4 ))
python=/usr/bin/python3  # Debian's interpreter: rospy and the message modules live in its dist-packages

work=$(mktemp -d /tmp/sharc_ros_soak.XXXXXX)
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
    for f in "$work"/node.log "$work"/sim.log; do
      echo "---- $(basename "$f") (last 20 lines) ----"
      tail -n 20 "$f" 2>/dev/null || true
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
