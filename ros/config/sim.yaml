# Overlay for the simulated session (sim.launch and the integration test), merged over
# config/default.yaml: the ROS settings of ros.yaml, and a shorter tare so a session starts quickly.
ros:
  rate: 100.0
  namespace: /iiwa
  watchdog_timeout: 0.1
  frame_id: iiwa_link_0
  status_rate: 20.0
  marker_rate: 10.0

wrench:
  tare_samples: 50             # 0.5 s at 100 Hz: the simulated hand stays off the handle meanwhile
