# Overlay for sharc_node on a robot driven through iiwa_stack, merged over config/default.yaml (the
# document the CLI uses): only what differs for ROS is here. See docs/ROS.md.
ros:
  rate: 100.0                  # control loop and command rate [Hz] (the authors' loop, reference.md 3);
                               # the core's `period` becomes 1 / rate
  namespace: /iiwa             # iiwa_stack's robot namespace
  state_pose_topic: state/CartesianPose
  state_wrench_topic: state/CartesianWrench
  command_pose_topic: command/CartesianPose
  watchdog_timeout: 0.1        # no wrench (or pose) for longer -> hold [s]; replaces safety.stale_timeout
  frame_id: iiwa_link_0        # base frame of poses and markers
  status_rate: 10.0            # ~status / ~posteriors / ~force, and at once on every change [Hz]
  marker_rate: 10.0            # ~markers [Hz]
  rt_priority: 0               # SCHED_FIFO priority of the control thread; 80 on a PREEMPT_RT machine
  require_rt: false            # true: exit when that priority is refused
