# Overlay for tests/ros_live.py, merged over config/default.yaml: the simulated session's ROS settings
# (ros/config/sim.yaml), a faster ~status for the speed samples, and the learned targets beside the
# given ones.
ros:
  rate: 100.0
  watchdog_timeout: 0.1
  status_rate: 50.0
  rt_priority: 80              # SCHED_FIFO where permitted (a warning where not)
wrench:
  tare_samples: 50
targets:
  source: both
