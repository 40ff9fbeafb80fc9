# Sourced by the ROS test scripts (tests/ros_*.sh): a private ROS master on a free local port in a
# scratch directory, and the cleanup that stops, on exit, every process the script started.
#   ros_private_master <scratch name>   sets $work, $port, $python and the ROS environment
#   ros_start_roscore                   starts roscore (its own session) and waits until it answers
#   pids+=($!)                          registers a process started with setsid
#   ros_kill_groups=1                   stop each registered process's whole session (default: the pid)
#   ros_on_failure() { ...; }           prints what helps, if the script ends with status != 0
# The script sets `status` to its result before it exits; it starts at 1, so an early exit is a failure.

python=/usr/bin/python3  # Debian's interpreter: rospy, dynamic_reconfigure and the messages live there
pids=()
status=1
ros_kill_groups=0
ros_on_failure() { :; }

ros_private_master() {
  work=$(mktemp -d "/tmp/$1.XXXXXX")
  export ROS_HOME=$work/ros_home
  export ROS_LOG_DIR=$work/log
  export ROS_HOSTNAME=127.0.0.1
  unset ROS_IP
  mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
  port=$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI=http://127.0.0.1:$port
  trap ros_cleanup EXIT
  trap 'exit 130' INT TERM
}

ros_signal() {  # <signal> <pid>: the process, or its session when ros_kill_groups=1
  if [ "$ros_kill_groups" = 1 ]; then kill "$1" -- "-$2" 2>/dev/null; else kill "$1" "$2" 2>/dev/null; fi
}

ros_cleanup() {
  # SIGINT first, newest first (roslaunch stops its nodes on it), then SIGKILL whatever is left.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do ros_signal -INT "${pids[i]}" || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do ros_signal -0 "$p" && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do ros_signal -KILL "$p" || true; done
  [ "$status" != 0 ] && ros_on_failure
  rm -rf "$work"
}

ros_start_roscore() {
  # setsid: roscore, rosmaster and rosout are their own session, so the test's own signals do not
  # reach them twice; they are stopped by the cleanup.
  setsid roscore -p "$port" >"$work/roscore.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 150); do
    "$python" -c "import rosgraph.masterapi as m, sys; sys.exit(0 if m.is_online() else 1)" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "roscore did not come up on port $port"
  exit 1
}
