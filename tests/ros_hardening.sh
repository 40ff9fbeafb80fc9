#!/usr/bin/env bash
# Hostile-integrator scenarios for sharc_node alone: a private roscore on a free local port,
# then tests/ros_hardening.py, which starts a fresh sharc_node per scenario and plays a scripted robot
# against it. Every process started here is stopped on exit; the run takes about a minute.
#   usage: ros_hardening.sh <sharc_node> <sharc_ros_state_burst> <source dir> [scenario,...]
set -euo pipefail

node=$1
burst=$2
src=$3
only=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
python=/usr/bin/python3  # Debian's interpreter: rospy and the message modules live in its dist-packages

work=$(mktemp -d /tmp/sharc_ros_hardening.XXXXXX)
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
    for f in "$work"/sharc_node_*.log; do
      [ -f "$f" ] || continue
      echo "---- $(basename "$f") (last 15 lines) ----"
      tail -n 15 "$f"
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
