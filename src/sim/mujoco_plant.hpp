#pragma once
//! The simulated KUKA LBR iiwa 14 R820 (models/iiwa14.xml) in MuJoCo, with an inner loop shaped like
//! the real robot's: Cartesian pose command -> damped-least-squares IK (joint targets, clamped to the
//! joint limits with a margin, limited to the maximum joint speeds) -> joint position servo (computed
//! torque with gravity compensation) -> mj_step. The operator's hand wrench acts on the handle body;
//! the wrist F/T sensor (or the robot's joint-torque based estimate) produces the sensed wrench.
//!
//! Frames: "tool" is the tool site 0.10 m beyond the wrist sensor; pose(), twist() and sensed_wrench()
//! refer to it. The sensed wrench is expressed in the tool-site frame with the torque taken about the
//! tool point, matching the controller's default `sensor_to_tool = identity`.

#include "sim/plant.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>

struct mjModel_;
struct mjData_;

namespace sharc::sim {

inline constexpr int kIiwaJoints = 7;
using JointVector = Eigen::Matrix<double, kIiwaJoints, 1>;

//! Pose-dependent error of the robot's own joint-torque based wrench estimate, base frame: a smooth,
//! deterministic function of the joint angles (the same pose always gives the same bias, as a model
//! error would), each force axis within +-force_amplitude [N], each torque axis within
//! +-torque_amplitude [N m].
[[nodiscard]] Wrench joint_torque_estimate_error(const JointVector& q_rad, double force_amplitude,
                                                 double torque_amplitude) noexcept;

struct MujocoIiwaConfig {
#ifdef SHARC_SOURCE_DIR
  std::string model_path = SHARC_SOURCE_DIR "/models/iiwa14.xml";  //!< MJCF file
#else
  std::string model_path = "models/iiwa14.xml";
#endif
  SensorModel sensor{};
  //! ForceTorqueSensor only: true (physical) -> the reading contains the handle's weight and inertia,
  //! so the controller needs `wrench.tool_mass = handle_mass()` and `wrench.tool_cog_sensor =
  //! handle_cog_tool()` (or taring); false -> the handle's static weight is removed from the reading
  //! (an ideally gravity-compensated sensor).
  bool sensor_sees_handle_load = true;
  //! Joint configuration the robot starts from and that seeds the IK of reset() [deg]
  //! (reference.md 4: A1=0, A2=-30, A4=60, A6=-90).
  std::array<double, kIiwaJoints> q_start_deg{0.0, -30.0, 0.0, 60.0, 0.0, -90.0, 0.0};
  //! Maximum joint speeds [deg/s] (reference.md 4).
  std::array<double, kIiwaJoints> max_joint_speed_deg_s{85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0};
  //! Distance kept from the hardware joint limits by the IK [deg].
  double joint_limit_margin_deg = 3.0;
  //! IK: Cartesian error feedback on top of the command's velocity feed-forward [1/s].
  double ik_position_gain = 200.0;
  double ik_orientation_gain = 200.0;
  //! IK: damping lambda of the damped least squares, J^T (J J^T + lambda^2 I)^-1 [m, rad mixed].
  double ik_damping = 0.02;
  //! IK: null-space pull toward the rest posture (the reset configuration) [1/s].
  double ik_nullspace_gain = 2.0;
  //! IK: null-space push away from a joint limit once within this band of the margin [deg].
  double ik_limit_band_deg = 15.0;
  //! Joint servo: natural frequency [Hz] and damping ratio of the computed-torque loop.
  double servo_bandwidth_hz = 25.0;
  double servo_damping_ratio = 1.0;
  //! reset(): IK iterations per seed, and the residual accepted as reached [m, rad].
  int reset_ik_iterations = 400;
  double reset_tolerance = 1e-6;

  //! Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class MujocoIiwaPlant final : public Plant {
 public:
  //! Loads the model; throws std::runtime_error (with MuJoCo's message) if it cannot, or if the model
  //! lacks the 7 hinge joints, the motors, the "handle" body, the "tool"/"ft_sensor" sites or the
  //! "ft_force"/"ft_torque" sensors. Starts at rest in `config.q_start_deg`.
  explicit MujocoIiwaPlant(const MujocoIiwaConfig& config = {});
  ~MujocoIiwaPlant() override;
  MujocoIiwaPlant(const MujocoIiwaPlant&) = delete;
  MujocoIiwaPlant& operator=(const MujocoIiwaPlant&) = delete;

  //! IK from a few seeds (the start configuration, turned toward the target about A1, and its mirrored
  //! elbow); the robot is put at rest at the solution closest to its seed, or at the best attempt.
  void reset(const Pose& start) override;
  //! Puts the robot at rest at joint positions `q_rad` (clamped to the IK's limits).
  void reset_joints(const JointVector& q_rad);
  //! A non-finite command (or a degenerate quaternion) is ignored: the previous one stays in force.
  void command(const Pose& pose, const Twist& twist) override;
  //! Runs round(dt / timestep) physics steps (at least one); each runs the IK and the servo.
  void step(double dt, const Wrench& hand_wrench_base) override;
  [[nodiscard]] Pose pose() const override { return pose_; }
  [[nodiscard]] Twist twist() const override { return twist_; }
  [[nodiscard]] Wrench sensed_wrench() const override { return sensed_; }
  [[nodiscard]] double time() const override;

  //! Tool-site pose for joint positions `q_rad` (kinematics only; uses a scratch buffer, not
  //! thread-safe).
  [[nodiscard]] Pose forward_kinematics(const JointVector& q_rad) const;
  [[nodiscard]] JointVector joint_positions() const;      //!< measured q [rad]
  [[nodiscard]] JointVector joint_velocities() const;     //!< measured q' [rad/s]
  [[nodiscard]] const JointVector& joint_targets() const noexcept { return q_target_; }  //!< [rad]
  [[nodiscard]] const JointVector& joint_lower_limits() const noexcept { return q_min_; }  //!< hardware [rad]
  [[nodiscard]] const JointVector& joint_upper_limits() const noexcept { return q_max_; }  //!< hardware [rad]
  [[nodiscard]] const JointVector& max_joint_speeds() const noexcept { return qd_max_; }   //!< [rad/s]
  //! The hand wrench of the last step, tool frame, about the tool point (the sensor's ground truth).
  [[nodiscard]] const Wrench& hand_wrench_tool() const noexcept { return hand_tool_; }
  [[nodiscard]] double handle_mass() const noexcept { return handle_mass_; }  //!< below the sensor [kg]
  //! Centre of mass of the handle relative to the tool point, tool frame [m].
  [[nodiscard]] const Vec3& handle_cog_tool() const noexcept { return handle_cog_tool_; }
  [[nodiscard]] double timestep() const noexcept { return timestep_; }  //!< physics step [s]
  [[nodiscard]] const MujocoIiwaConfig& config() const noexcept { return config_; }
  //! Physics steps in which the IK scaled its joint velocity to respect the speed limits.
  [[nodiscard]] std::uint64_t speed_limited_steps() const noexcept { return speed_limited_steps_; }
  //! Physics steps in which at least one joint target was clamped at the IK's limit.
  [[nodiscard]] std::uint64_t limit_clamped_steps() const noexcept { return limit_clamped_steps_; }
  [[nodiscard]] std::uint64_t rejected_commands() const noexcept { return rejected_commands_; }
  //! Residual of the last reset(): position [m] and orientation [rad] error of the IK solution.
  [[nodiscard]] double reset_position_error() const noexcept { return reset_position_error_; }
  [[nodiscard]] double reset_orientation_error() const noexcept { return reset_orientation_error_; }

  //! Raw MuJoCo access (e.g. for a viewer); do not step it behind the plant's back.
  [[nodiscard]] const mjModel_* mj_model() const noexcept { return model_.get(); }
  [[nodiscard]] const mjData_* mj_data() const noexcept { return data_.get(); }

 private:
  struct ModelDeleter {
    void operator()(mjModel_* m) const noexcept;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const noexcept;
  };
  using Jacobian = Eigen::Matrix<double, 6, kIiwaJoints>;

  //! Kinematics of q in the scratch data: tool pose and (optionally) the 6x7 Jacobian [linear; angular].
  void kinematics(const JointVector& q_rad, Pose& tool_base, Jacobian* jacobian) const;
  //! Iterative IK for reset(): returns the position/orientation residual.
  void solve_static_ik(const Pose& target, JointVector& q_rad, double& position_error,
                       double& orientation_error) const;
  void ik_update(double h);
  void servo();
  void apply_hand_wrench(const Wrench& hand_wrench_base);
  void read_state();
  void read_sensor(double dt);
  [[nodiscard]] JointVector clamp_to_margin(const JointVector& q_rad) const;

  MujocoIiwaConfig config_;
  std::unique_ptr<mjModel_, ModelDeleter> model_;
  std::unique_ptr<mjData_, DataDeleter> data_;     //!< the simulated robot
  std::unique_ptr<mjData_, DataDeleter> ik_data_;  //!< scratch for the IK's kinematics
  SensorNoise noise_;

  int tool_site_ = -1;
  int sensor_site_ = -1;
  int handle_body_ = -1;
  int force_adr_ = -1;
  int torque_adr_ = -1;
  double timestep_ = 0.001;
  double kp_ = 0.0;  //!< servo stiffness [1/s^2] (scaled by the mass matrix)
  double kd_ = 0.0;  //!< servo damping [1/s]
  double handle_mass_ = 0.0;
  Vec3 handle_cog_tool_{Vec3::Zero()};
  Vec3 tool_from_sensor_{Vec3::Zero()};  //!< tool point relative to the sensor origin, sensor frame [m]

  JointVector q_min_{JointVector::Zero()}, q_max_{JointVector::Zero()};  //!< hardware limits [rad]
  JointVector q_lo_{JointVector::Zero()}, q_hi_{JointVector::Zero()};    //!< IK limits (with margin)
  JointVector qd_max_{JointVector::Zero()};
  JointVector q_start_{JointVector::Zero()};
  JointVector q_rest_{JointVector::Zero()};     //!< null-space posture [rad]
  JointVector q_target_{JointVector::Zero()};   //!< servo set point [rad]
  JointVector qd_target_{JointVector::Zero()};  //!< servo velocity feed-forward [rad/s]

  Pose pose_command_{};
  Twist twist_command_{};
  Pose pose_{};
  Twist twist_{};
  Wrench hand_tool_{};
  Wrench sensed_{};
  std::uint64_t speed_limited_steps_ = 0;
  std::uint64_t limit_clamped_steps_ = 0;
  std::uint64_t rejected_commands_ = 0;
  double reset_position_error_ = 0.0;
  double reset_orientation_error_ = 0.0;
};

}  // namespace sharc::sim
