# Overlay for the simulated session (sim.launch and the integration test), merged over
# config/default.yaml: the ROS settings of ros.yaml, and a shorter tare so a session starts quickly.
ros:
  rate: 100.0
  namespace: /iiwa
  watchdog_timeout: 0.1
  frame_id: iiwa_link_0
  status_rate: 20.0
  marker_rate: 10.0
  rt_priority: 80              # SCHED_FIFO where permitted (a warning, not an error, where not): keeps
                               # the command rate on a machine busy with other work

wrench:
  tare_samples: 50             # 0.5 s at 100 Hz: the simulated hand stays off the handle meanwhile
