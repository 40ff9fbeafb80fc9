#!/usr/bin/env bash
# docs/ROS.md's "Record your operators, train, deploy", run as written: the block between its
# record-train-deploy markers goes to bash in an empty directory, on a private roscore (a free local
# port), with build/bin on PATH. tests/ros_record_train_deploy.py then checks the recordings (one row
# per control cycle; the deployed model's reading of the second operator) and kills sharc_node in the
# middle of a third session's step (the completed steps readable, the partial one absent).
#   usage: ros_record_train_deploy.sh <dir containing the sharc package> <build/bin> <source dir>
set -euo pipefail
source "$(dirname "$0")/ros_private_master.sh"

package_parent=$1
bin_dir=$2
src=$3

ros_private_master sharc_record_test
mkdir -p "$work/empty"
export ROS_PACKAGE_PATH=$package_parent${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}
export PATH=$bin_dir:$PATH

ros_kill_groups=1
ros_on_failure() {
  for f in "$work"/empty/session/*.log "$work"/block.log; do
    [ -f "$f" ] && { echo "---- $f (last 30 lines) ----"; tail -n 30 "$f"; }
  done
}

# Each group (roscore; the documented block with its roslaunch) is its own session: stopped by group.
ros_start_roscore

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
