#!/usr/bin/env bash
# The long soak of the ROS adapters: sharc_node + sharc_sim_node (MuJoCo plant, the simulated operator
# grabbing and letting go) under a steady mix of faults, for 10 minutes by default (tests/ros_soak.py
# says which faults and what is measured). Gates on envelope violations and unreleased holds, and on
# the figures: RSS growth after the warm-up < 1 MiB, command rate within 1 %, node latency p99 below one
# control period. `ctest -R ros_soak` runs a 60 s version that gates on the first two only.
#
#   scripts/ros_soak.sh [seconds] [plant: mujoco|ideal] [--seed N]
#
# Environment: SHARC_BUILD (build directory with bin/sharc_node and bin/sharc_sim_node, configured
# with -DSHARC_BUILD_ROS=ON; default build).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SHARC_BUILD:-$root/build}"
seconds="${1:-600}"
plant="${2:-mujoco}"
shift $(( $# < 2 ? $# : 2 ))
for b in sharc_node sharc_sim_node; do
  [ -x "$build/bin/$b" ] || { echo "ros_soak.sh: $build/bin/$b not built (cmake -DSHARC_BUILD_ROS=ON)" >&2; exit 1; }
done
exec bash "$root/tests/ros_soak.sh" "$build/bin" "$root" "$seconds" "$plant" --gate-figures "$@"
