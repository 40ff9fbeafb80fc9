# sharc default configuration: one YAML document for the CLI, the simulator and the ROS node.
# Units are SI; frames are named. Every key is optional; omitted keys keep the values shown here.
# Values marked (authors) come from the paper authors' own code; see docs/TUNING.md for guidance.

period: 0.001                  # nominal control period tau [s] (1 kHz)

wrench:                        # preprocessing of the F/T reading (sensor frame -> base frame)
  sensor_to_tool: [0, 0, 0, 1] # rotation sensor -> tool as quaternion [x, y, z, w]
  tool_mass: 0.0               # mass hanging below the sensor [kg]; 0 = no gravity compensation
  tool_cog: [0, 0, 0]          # its centre of gravity in the sensor frame [m]
  gravity: [0, 0, -9.81]       # gravity in the base frame [m/s^2]
  tare_samples: 200            # samples averaged for the sensor bias at start; 0 = no taring
  lowpass_cutoff: 15.0         # first-order low-pass cutoff [Hz]; 0 = off
  force_deadband: 1.0          # radial deadband on the force [N]
  torque_deadband: 0.1         # radial deadband on the torque [N m]

admittance:                    # Eq. 2 / Eq. 6
  mass: [10, 10, 10]           # virtual mass M per base axis [kg] (authors)
  damping: [255, 255, 255]     # virtual damping D [N s/m] (authors); free-motion speed = F / D
  stiffness: [0, 0, 0]         # virtual stiffness K [N/m]; 0 for co-manipulation (Sec. 3)
  rotation_enabled: [false, false, false]  # rotational admittance per tool axis; off = hold
  rotational_inertia: [1, 1, 1]            # [kg m^2] (authors)
  rotational_damping: [50, 50, 50]         # [N m s/rad] (authors)

motion:                        # autonomous motion generator, Eq. 3-5
  omega: 2.0                   # natural frequency w [rad/s]
  zeta: 1.0                    # damping ratio; 1 = critically damped
  max_velocity: 0.25           # |Xd'| [m/s]
  max_acceleration: 1.0        # |Xd''| [m/s^2]

intention:                     # operator intention estimation, Sec. 4
  posterior_time_constant: 0.05  # causal filter on the class posteriors [s]; 0 = off
  behaviours:                  # class name in the model -> controller behaviour (Table 1)
    accompany: accompany
    opposite: opposite
    coinciding: coinciding
    coinciding_deviation: coinciding_deviation
    opposite_deviation: opposite # the lab recordings' extra class

targets:                       # target prediction, Sec. 6
  candidates:                  # known candidate targets, base frame [m]
    - [0.55, 0.25, 0.30]
    - [0.55, -0.25, 0.30]
    - [0.40, 0.35, 0.30]
    - [0.40, -0.35, 0.30]
  max_candidates: 16           # capacity reserved at start (run-time updates must fit)
  predict: true                # select the target the operator heads for
  decision_time: 0.1           # a unique Coinciding must persist this long to select [s]
  reach_tolerance: 0.02        # a target is reached within this distance [m]
  min_path_length: 0.05        # candidates this close to the decision start are not selectable [m]

shared:                        # shared controller, Sec. 5 / Algorithm 1
  enabled: true                # false = passive mode (pure admittance, the paper's baseline P)
  transition_time: 0.2         # gamma of Eq. 7 [s]
  restart_on_opposite: true    # a persistent Opposite drops the predicted target (Sec. 6)

safety:                        # enforced inside the loop
  max_velocity: 0.25           # Cartesian speed [m/s] (ISO 10218 reduced speed)
  max_acceleration: 3.0        # [m/s^2]
  max_angular_velocity: 1.0    # [rad/s]
  max_angular_acceleration: 5.0  # [rad/s^2]
  workspace_min: [0.20, -0.60, 0.15]  # workspace box, base frame [m]
  workspace_max: [0.80, 0.60, 0.80]
  force_limit: 140.0           # protective stop above this force [N] (ISO/TS 15066, hands)
  stale_timeout: 0.1           # wrench older than this is stale [s]
  release_force: 2.0           # holds end only below this force [N] ...
  release_time: 0.2            # ... sustained this long [s]
  max_dt: 0.1                  # larger time steps are rejected as invalid input [s]
