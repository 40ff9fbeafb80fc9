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
  # What the node accepts from the robot (docs/ROS.md, "What the node refuses"):
  state_wrench_frame: iiwa_link_ee  # header.frame_id of the wrench (the sensor frame): set it to your
                               # driver's; '' accepts any. The pose's (state_pose_frame) is frame_id.
  stamp_policy: arrival        # sample ages from arrival times; `sensor`: from header.stamp, for a robot
                               # whose clock is synchronised with this machine's
  stamp_tolerance: 0.05        # stamps this far ahead of the node's clock are still accepted [s]
  max_reach: 1.4               # a measured position farther from the base is refused [m] (and one
                               # farther than safety.measured_position_margin outside the box)
  log_period: 1.0              # each kind of log line at most once per period, the rest summarised [s]
