#!/usr/bin/env bash
# docs/ROS.md's "Record your operators, train, deploy", run as written: the block between its
# record-train-deploy markers goes to bash in an empty directory, on a private roscore (a free local
# port), with build/bin on PATH. tests/ros_record_train_deploy.py then checks the recordings (one row
# per control cycle; the deployed model's reading of the second operator) and kills sharc_node in the
# middle of a third session's step (the completed steps readable, the partial one absent).
#   usage: ros_record_train_deploy.sh <dir containing the sharc package> <build/bin> <source dir>
set -euo pipefail

package_parent=$1
bin_dir=$2
src=$3
python=/usr/bin/python3  # Debian's interpreter: rospy and the message modules live in its dist-packages

work=$(mktemp -d /tmp/sharc_record_test.XXXXXX)
export ROS_HOME=$work/ros_home
export ROS_LOG_DIR=$work/log
export ROS_HOSTNAME=127.0.0.1
unset ROS_IP
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR" "$work/empty"
port=$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port
export ROS_PACKAGE_PATH=$package_parent${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}
export PATH=$bin_dir:$PATH

pids=()
status=1
cleanup() {
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -INT -- "-${pids[i]}" 2>/dev/null || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do kill -0 -- "-$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL -- "-$p" 2>/dev/null || true; done
  if [ "$status" != 0 ]; then
    for f in "$work"/empty/session/*.log "$work"/block.log; do
      [ -f "$f" ] && { echo "---- $f (last 30 lines) ----"; tail -n 30 "$f"; }
    done
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Each group (roscore; the documented block with its roslaunch) is its own session: stopped by group.
setsid roscore -p "$port" >"$work/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 150); do
  "$python" -c "import rosgraph.masterapi as m, sys; sys.exit(0 if m.is_online() else 1)" 2>/dev/null && break
  sleep 0.1
done

# The documented commands, byte for byte.
sed -n '/<!-- record-train-deploy:begin -->/,/<!-- record-train-deploy:end -->/p' "$src/docs/ROS.md" |
  sed '1,2d;$d' | sed '$d' >"$work/block.sh"
grep -q 'sharc train' "$work/block.sh" || { echo "no record-train-deploy block in docs/ROS.md"; exit 1; }
cd "$work/empty"
set +e
setsid timeout 420 bash -euo pipefail "$work/block.sh" >"$work/block.log" 2>&1 &
block=$!
pids+=($block)
wait $block
block_status=$?
set -e
cat "$work/block.log"
[ "$block_status" = 0 ] || { echo "the documented block failed (exit $block_status)"; exit 1; }

set +e
timeout 240 "$python" "$src/tests/ros_record_train_deploy.py" --session "$work/empty/session" \
  --protocol "$src/ros/config/protocol.yaml" --block-log "$work/block.log" --sharc "$bin_dir/sharc"
status=$?
set -e
exit $status
