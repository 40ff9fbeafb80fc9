# sharc configuration: one YAML document for the CLI, the simulator and the ROS node.
# Units are SI, frames are named. Every key is optional: an omitted key has the value shown here.
# Written by `sharc config --defaults` from the parameter tables; docs/PARAMETERS.md gives types and
# bounds, docs/TUNING.md guidance. (authors): a value from the paper authors' own code.
# The `ros` section is read by the ROS node only (docs/ROS.md, ros/config/*.yaml).

period: 0.001  # nominal control period tau (1 kHz) [s]

wrench:  # preprocessing of the F/T reading (sensor frame -> base frame)
  sensor_to_tool: [0, 0, 0, 1]  # rotation sensor -> tool (flange) frame, quaternion [x, y, z, w]
  tool_mass: 0                  # mass hanging below the sensor (handle, gripper); 0 = no gravity compensation [kg]
  tool_cog_sensor: [0, 0, 0]    # centre of gravity of that mass in the sensor frame [m]
  gravity_base: [0, 0, -9.81]   # gravity in the base frame [m/s^2]
  tare_samples: 200             # samples averaged for the sensor bias at start and on request; 0 = no taring
  lowpass_cutoff: 15            # first-order low-pass cutoff on force and torque; 0 = off [Hz]
  force_deadband: 1             # radial deadband on the force [N]
  torque_deadband: 0.1          # radial deadband on the torque [N m]

admittance:  # the admittance law, Eq. 2 / Eq. 6
  mass: [10, 10, 10]                       # virtual mass M per base axis (authors: 10) [kg]
  damping: [255, 255, 255]                 # virtual damping D per base axis (authors: 255); free-motion speed = F / D; 0 would leave a released robot coasting [N s/m]
  stiffness: [0, 0, 0]                     # virtual stiffness K per base axis; 0 for co-manipulation (Sec. 3) [N/m]
  rotation_enabled: [false, false, false]  # rotational admittance per tool axis, driven by the measured torque; a disabled axis holds
  rotational_inertia: [1, 1, 1]            # rotational inertia per tool axis (authors: 1) [kg m^2]
  rotational_damping: [50, 50, 50]         # rotational damping per tool axis (authors: 50) [N m s/rad]
  law: constant                            # constant: M and D fixed (Eq. 6); duchaine / lecours: the variable-admittance baselines (docs/SIMULATION.md)

  duchaine:  # law duchaine: damping from the force derivative (Duchaine & Gosselin 2007)
    alpha: 4                        # c = c0 - alpha f' sgn(x'); 4 = (c0 - damping_min) / 50 N/s: a brisk push (10 N in 0.2 s) reaches the floor [s^2/m]
    damping_min: 51                 # lower clamp of c; 51 = c0 / 5: a 10 N push then moves at 0.2 m/s, under the 0.25 m/s speed limit [N s/m]
    damping_max: 510                # upper clamp of c; 510 = 2 c0: braking halves the speed [N s/m]
    force_rate_time_constant: 0.05  # first-order low-pass on f' (corner 3 Hz: voluntary force changes pass, tremor at 8-12 Hz does not) [s]

  lecours:  # law lecours: damping and mass from velocity and acceleration (Lecours et al. 2012)
    alpha: 200        # c = c0 -/+ alpha |x''|; 200 ~ (c0 - damping_min) / 1 m/s^2, the autonomy's own acceleration limit [N s^3/m^2]
    damping_min: 51   # lower clamp of c (c0 / 5, as for duchaine) [N s/m]
    damping_max: 510  # upper clamp of c (2 c0, as for duchaine) [N s/m]
    scale_mass: true  # the mass follows the damping, m = m0 c / c0 (the paper's option)

motion:  # the autonomous motion generator, Eq. 3-5
  omega: 2             # natural frequency w of the motion generator (Eq. 3) [rad/s]
  zeta: 1              # damping ratio of Eq. 3; 1 = critically damped
  max_velocity: 0.25   # limit on |Xd'| [m/s]
  max_acceleration: 1  # limit on |Xd''| [m/s^2]

intention:  # operator intention estimation, Sec. 4
  posterior_time_constant: 0.05  # time constant T of the causal filter on the class posteriors, p_f += dt / (T + dt) (p - p_f); 0 = off [s]
  decision_margin: 0             # hysteresis of the decided class: another class replaces it only once its filtered posterior exceeds the decided one's by more than this; 0 = the argmax
  no_contact_time: 0.1           # not touching: once the preprocessed force has been zero (inside the deadband) this long, the behaviour is Accompany; 0 = off [s]
  behaviours:                    # class name in the model -> controller behaviour (Table 1; opposite_deviation: the lab recordings' extra class)
    accompany: accompany
    opposite: opposite
    coinciding: coinciding
    coinciding_deviation: coinciding_deviation
    opposite_deviation: opposite
  simd_width: 0                  # vector width of the classifier and feature kernels: 0 = the widest this CPU runs; 2, 4 or 8 caps it

targets:  # target prediction, Sec. 6
  candidates:                 # known candidate targets, base frame (at most 32) [m]
    - [0.55, 0.25, 0.3]
    - [0.55, -0.25, 0.3]
    - [0.4, 0.35, 0.3]
    - [0.4, -0.35, 0.3]
  source: given               # given: the candidates above; learned: the places the operator dwells at; both: given first, then learned
  learned: []                 # learned places the session starts with (sharc targets writes them), base frame (at most 32) [m]
  predict: true               # select the target the operator heads for (Sec. 6); false = only by request
  prediction: belief          # paper: the unique Coinciding candidate (Sec. 6); belief: a posterior over the candidates, computed only with this rule (docs/ARCHITECTURE.md)
  decision_time: 0.1          # paper rule: a unique Coinciding (to select) must persist this long; both: an Opposite (to restart), counted once it is the mode (shared.mode_confirm_time) [s]
  reach_tolerance: 0.02       # a target is reached within this distance [m]
  min_path_length: 0.05       # candidates this close to the decision start are not selectable [m]
  belief_evidence_time: 0.25  # belief: a classification's log-odds count once per this time (consecutive cycles are not independent) [s]
  belief_memory_time: 1       # belief: accumulated evidence fades with this time constant (the operator may change goal) [s]
  belief_motion_scale: 0.05   # belief: a detour of this length on the way to a candidate, in the motion the operator induced, costs e^-1 [m]
  belief_select: 0.8          # belief: a candidate this probable is selected
  belief_switch: 0.9          # belief: another candidate this probable replaces the selected one
  belief_release: 0.15        # belief: a selected candidate less probable than this is given up
  evidence_force: 2           # both rules: a force F_t (after the deadband) below this says nothing of the goal: the belief keeps what it had, the paper rule's timer stops (docs/ARCHITECTURE.md) [N]
  select_push_time: 0.1       # both rules: a selection needs F_t at least evidence_force for this long without a break, and the candidate read Coinciding (docs/ARCHITECTURE.md) [s]

target_learning:  # targets from demonstration: dwells become candidate places
  dwell_speed: 0.03        # a dwell: the measured speed (low-passed) stays below this (4.5 mm in dwell_time) ... [m/s]
  dwell_time: 0.15         # ... for at least this long [s]
  move_speed: 0.05         # a stop counts once: the next needs the speed above this first (at least dwell_speed), or the stop left by turn_distance [m/s]
  speed_filter_time: 0.05  # time constant of the low-pass on the measured speed [s]
  dwell_force: 20          # a push above this while the robot stands is a stall against a limit, not a dwell [N]
  merge_radius: 0.05       # a dwell this close to a place in the horizontal plane is a visit to it; two places this close merge [m]
  merge_height: 0.1        # ... and at most this far above or below it (the hand lowers to grasp; a shelf above is another place) [m]
  turn_distance: 0.05      # a stop's way in is the last this much of the path; its way out, the first this much after it [m]
  turn_angle: 1.05         # a stop is a visit when the way out turns from the way in by at least this, 60 deg (0: every stop) [rad]
  promote_visits: 2        # a place visited this often is a selectable candidate
  position_memory: 8       # a place's position is the mean of its last visits, about this many (a moved fixture is followed)
  forget_time: 900         # a place unvisited for this much operating time (cycles that are Ok) is forgotten [s]

shared:  # the shared controller, Sec. 5 / Algorithm 1
  enabled: true              # false = H-L control disabled: pure admittance, the paper's passive mode P
  transition_time: 0.2       # gamma of Eq. 7, the smoothing of mode switches; 0 = off [s]
  restart_on_opposite: true  # a persistent Opposite drops a predicted target (Sec. 6)
  yield_onset: 10            # guidance yields once the operator's force against it exceeds this ... [N]
  yield_full: 25             # ... and is gone at this force: the robot then only follows the operator [N]
  override_time: 1           # guidance yielding this long (net of the time it does not) is an override: the selection is dropped, the decision restarts [s]
  mode_confirm_time: 0.2     # Alg. 1: the mode follows a new class on the executed path once that class's mode has persisted this long; 0 = at once [s]

tank:  # passivity guard: an energy tank on the autonomous motion
  enabled: true      # fade the autonomy to passive when the tank is empty; false: only measured (docs/SAFETY.md)
  capacity: 6.25     # largest level; 6.25 = 1 s of the strongest guidance push (shared.yield_full 25 N) at the 0.25 m/s speed limit [J]
  initial: 6.25      # level at start and after reset() [J]
  fade_level: 1.25   # at or below: depleted, the autonomy fades to passive; 1.25 = that push over one Eq. 7 fade (0.2 s) [J]
  resume_level: 2.5  # a depleted tank lets the autonomy resume above this level ... [J]
  resume_force: 2    # ... once the operator's force is at most this (as safety.release_force): a person still resisting is not pushed again [N]
  harvest: 1         # share sigma of the admittance's dissipated power stored in the tank; 0 = a fixed budget that only a falling mass refills

safety:  # the safety envelope, enforced inside the loop
  max_velocity: 0.25                # Cartesian speed limit (ISO 10218 reduced speed for hand guiding) [m/s]
  max_acceleration: 3               # Cartesian acceleration limit [m/s^2]
  max_angular_velocity: 1           # angular speed limit [rad/s]
  max_angular_acceleration: 5       # angular acceleration limit [rad/s^2]
  workspace_min: [0.2, -0.6, 0.15]  # workspace box, lower corner, base frame [m]
  workspace_max: [0.8, 0.6, 0.8]    # workspace box, upper corner, base frame [m]
  force_limit: 140                  # protective stop above this operator force (ISO/TS 15066, hands) [N]
  stale_timeout: 0.1                # wrench samples older than this are stale: hold [s]
  release_force: 2                  # a hold is released only below this force ... [N]
  release_time: 0.2                 # ... sustained this long [s]
  max_dt: 0.1                       # a time step above this is invalid input [s]
  tracking_error_limit: 0.05        # a measured position this far from the command's trail holds and re-synchronises to the robot; 0 = off [m]
  tracking_lag: 0.35                # the trail: where the command was over this long (the robot's driver may lag it so much); 0 = the last command [s]
  measured_position_margin: 0.1     # a measured position farther than this outside the workspace box is a sensor fault: invalid input, the command holds [m]

case_study:  # the simulated case study of Sec. 7 (sharc case-study)
  objects:                  # positions of the objects to pick (1 to 8) [m]
    - [0.45, 0.4, 0.25]
    - [0.62, 0.28, 0.25]
    - [0.7, 0.05, 0.25]
  places:                   # positions to place them (at least as many as objects, at most 8) [m]
    - [0.45, -0.4, 0.25]
    - [0.62, -0.28, 0.25]
    - [0.7, -0.05, 0.25]
  start: [0.5, 0, 0.45]     # end-effector start, base frame [m]
  goal_tolerance: 0.025     # the gripper can act within this distance of a target [m]
  dwell_time: 0.25          # the robot holds still this long at a target while the gripper acts (with pause_time and the operator's reaction time: the real passive session's stops) [s]
  pause_time: 0.2           # hands off between actions [s]
  action_timeout: 40        # an action not completed by then fails [s]
  users: 3                  # held-out simulated users
  trials: 2                 # trials per user and mode
  seed: 1                   # seed of the task orders and the noise
  log_decimation: 10        # per-step logs keep every n-th control step
  fatigue_time_constant: 1  # of the fatigue proxy, |F| low-passed [s]
  hold_release_time: 0.4    # an operator whose robot stays in a safety hold this long lets go, then starts the reach again [s]

  faults:  # sensor faults injected between the simulated sensor and the controller
    enabled: false         # inject sensor faults (also --faults)
    dropout_rate: 0.05     # the wrench stream stops and the last sample ages [1/s]
    dropout_duration: 0.3  # of a dropout (longer than safety.stale_timeout) [s]
    nan_burst_rate: 0.1    # bursts of NaN readings [1/s]
    nan_burst_samples: 20  # consecutive NaN samples per burst
    spike_rate: 0.03       # force spikes (a knock on the sensor) [1/s]
    spike_force: 180       # of a spike (above the 140 N overload limit) [N]
    spike_duration: 0.005  # of a spike [s]
    drift_rate: 0.05       # bias drift episodes [1/s]
    drift_speed: 1         # of the force bias during an episode [N/s]
    drift_duration: 2      # of an episode [s]

interface:  # the simulated robot's interface between the command and the measured pose (sim only)
  profile: none                # none (a direct connection), iiwa_stack (the real lab arm's figures) or custom (the keys below)
  delay: 0                     # the arm receives each command this much later [s]
  ripple_amplitude: [0, 0, 0]  # peak of the arm's ripple while it moves, per base axis [m]
  ripple_frequency: 2.9        # of the ripple [Hz]
  moving_speed: 0.005          # the ripple runs while the arm's command is faster than this [m/s]
  ripple_ramp_time: 0.1        # the ripple fades in and out over this long [s]
