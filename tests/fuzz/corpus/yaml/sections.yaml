period: 0.001
wrench:
  tare_samples: 200
  lowpass_cutoff: 15.0
  sensor_to_tool: [0, 0, 0, 1]
admittance:
  mass: [10, 10, 10]
  damping: [255, 255, 255]
  rotation_enabled: [false, true, false]
safety:
  max_velocity: 0.25
  workspace_min: [0.2, -0.6, 0.15]
  workspace_max: [0.8, 0.6, 0.8]
  force_limit: 140
