#include "sim/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace sharc::sim {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("MujocoIiwaConfig.") + field + ": " + what);
}

[[noreturn]] void model_error(const std::string& path, const std::string& what) {
  throw std::runtime_error("MujocoIiwaPlant: model '" + path + "': " + what);
}

//! Rotation vector (axis * angle, base frame) that turns `current` into `target`, shortest way.
Vec3 rotation_error(const Quat& target, const Quat& current) {
  Quat dq = target * current.conjugate();
  if (dq.w() < 0.0) dq.coeffs() = -dq.coeffs();
  const Vec3 v = dq.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  return v * (2.0 * std::atan2(s, dq.w()) / s);
}

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

//! The estimate's white noise is larger than the F/T sensor's by `estimate_noise_scale`.
SensorModel noise_model_for(const SensorModel& s) {
  SensorModel n = s;
  if (s.kind == SensorModel::Kind::JointTorqueEstimate) {
    n.force_noise_std *= s.estimate_noise_scale;
    n.torque_noise_std *= s.estimate_noise_scale;
  }
  return n;
}

Pose read_site_pose(const mjData* d, int site) {
  Pose p;
  p.position = Eigen::Map<const Vec3>(d->site_xpos + 3 * site);
  p.orientation = Quat(Mat3(Eigen::Map<const RowMat3>(d->site_xmat + 9 * site))).normalized();
  return p;
}

}  // namespace

Wrench joint_torque_estimate_error(const JointVector& q, double force_amplitude,
                                   double torque_amplitude) noexcept {
  // Fixed "model error" harmonics: each axis mixes two sinusoids of integer combinations of the joint
  // angles (weights 0.6 + 0.4, so |value| <= 1). Mostly the gravity-loaded joints A2, A4, A6, as a
  // wrong link mass or centre of mass in the robot's dynamic model would produce.
  static constexpr double k1[6][kIiwaJoints] = {{1, 1, 0, 1, 0, 0, 0}, {0, 1, 1, 0, 1, 1, 0},
                                                {0, 2, 0, 1, 0, 1, 0}, {0, 1, 0, 0, 1, 1, 1},
                                                {1, 0, 1, 1, 0, 1, 0}, {0, 1, 0, 1, 1, 0, 1}};
  static constexpr double k2[6][kIiwaJoints] = {{0, 2, 1, 0, 0, 1, 0}, {1, 0, 0, 2, 0, 0, 1},
                                                {1, 0, 1, 0, 1, 0, 0}, {0, 0, 2, 1, 0, 0, 0},
                                                {0, 1, 0, 0, 0, 2, 1}, {1, 0, 0, 0, 1, 1, 0}};
  static constexpr double phase1[6] = {0.3, 1.1, 2.0, 2.7, 0.8, 1.9};
  static constexpr double phase2[6] = {1.4, 0.2, 2.5, 0.6, 3.0, 1.7};
  double e[6];
  for (int a = 0; a < 6; ++a) {
    double s1 = phase1[a];
    double s2 = phase2[a];
    for (int j = 0; j < kIiwaJoints; ++j) {
      s1 += k1[a][j] * q[j];
      s2 += k2[a][j] * q[j];
    }
    e[a] = 0.6 * std::sin(s1) + 0.4 * std::sin(s2);
  }
  return Wrench{force_amplitude * Vec3(e[0], e[1], e[2]), torque_amplitude * Vec3(e[3], e[4], e[5])};
}

void MujocoIiwaConfig::validate() const {
  require(!model_path.empty(), "model_path", "must name an MJCF file");
  for (double q : q_start_deg) require(std::isfinite(q), "q_start_deg", "must be finite [deg]");
  for (double v : max_joint_speed_deg_s)
    require(std::isfinite(v) && v > 0.0, "max_joint_speed_deg_s", "must be > 0 [deg/s]");
  require(std::isfinite(joint_limit_margin_deg) && joint_limit_margin_deg >= 0.0 &&
              joint_limit_margin_deg < 30.0,
          "joint_limit_margin_deg", "must be in [0, 30) [deg]");
  require(std::isfinite(ik_position_gain) && ik_position_gain > 0.0, "ik_position_gain", "must be > 0 [1/s]");
  require(std::isfinite(ik_orientation_gain) && ik_orientation_gain > 0.0, "ik_orientation_gain",
          "must be > 0 [1/s]");
  require(std::isfinite(ik_damping) && ik_damping > 0.0, "ik_damping", "must be > 0");
  require(std::isfinite(ik_nullspace_gain) && ik_nullspace_gain >= 0.0, "ik_nullspace_gain",
          "must be >= 0 [1/s]");
  require(std::isfinite(ik_limit_band_deg) && ik_limit_band_deg >= 0.0, "ik_limit_band_deg",
          "must be >= 0 [deg]");
  require(std::isfinite(servo_bandwidth_hz) && servo_bandwidth_hz > 0.0, "servo_bandwidth_hz",
          "must be > 0 [Hz]");
  require(std::isfinite(servo_damping_ratio) && servo_damping_ratio > 0.0, "servo_damping_ratio",
          "must be > 0");
  require(reset_ik_iterations > 0, "reset_ik_iterations", "must be > 0");
  require(std::isfinite(reset_tolerance) && reset_tolerance > 0.0, "reset_tolerance", "must be > 0");
  const SensorModel& s = sensor;
  require(std::isfinite(s.force_noise_std) && s.force_noise_std >= 0.0, "sensor.force_noise_std",
          "must be >= 0 [N]");
  require(std::isfinite(s.torque_noise_std) && s.torque_noise_std >= 0.0, "sensor.torque_noise_std",
          "must be >= 0 [N m]");
  require(std::isfinite(s.bias_drift_rate) && s.bias_drift_rate >= 0.0, "sensor.bias_drift_rate",
          "must be >= 0 [N/sqrt(s)]");
  require(s.initial_bias.allFinite(), "sensor.initial_bias", "must be finite [N]");
  require(std::isfinite(s.estimate_error) && s.estimate_error >= 0.0, "sensor.estimate_error",
          "must be >= 0 [N]");
  require(std::isfinite(s.estimate_torque_error) && s.estimate_torque_error >= 0.0,
          "sensor.estimate_torque_error", "must be >= 0 [N m]");
  require(std::isfinite(s.estimate_noise_scale) && s.estimate_noise_scale >= 0.0,
          "sensor.estimate_noise_scale", "must be >= 0");
}

void MujocoIiwaPlant::ModelDeleter::operator()(mjModel_* m) const noexcept { mj_deleteModel(m); }
void MujocoIiwaPlant::DataDeleter::operator()(mjData_* d) const noexcept { mj_deleteData(d); }

MujocoIiwaPlant::MujocoIiwaPlant(const MujocoIiwaConfig& config)
    : config_(config), noise_(noise_model_for(config.sensor)) {
  config_.validate();
  const std::string& path = config_.model_path;

  char error[1024] = "";
  model_.reset(mj_loadXML(path.c_str(), nullptr, error, sizeof error));
  if (!model_) model_error(path, error[0] != '\0' ? error : "mj_loadXML failed");
  const mjModel* m = model_.get();

  // The plant relies on this structure: 7 hinges in chain order, one ideal motor per joint.
  if (m->nq != kIiwaJoints || m->nv != kIiwaJoints || m->njnt != kIiwaJoints || m->nu != kIiwaJoints)
    model_error(path, "expected 7 joints (nq = nv = 7) and 7 actuators");
  for (int i = 0; i < kIiwaJoints; ++i) {
    if (m->jnt_type[i] != mjJNT_HINGE || m->jnt_qposadr[i] != i || m->jnt_dofadr[i] != i)
      model_error(path, "joint " + std::to_string(i) + " is not the chain's hinge number " + std::to_string(i));
    if (!m->jnt_limited[i]) model_error(path, "joint " + std::to_string(i) + " has no range");
    if (m->actuator_trntype[i] != mjTRN_JOINT || m->actuator_trnid[2 * i] != i ||
        m->actuator_gear[6 * i] != 1.0 || m->actuator_dyntype[i] != mjDYN_NONE ||
        m->actuator_gaintype[i] != mjGAIN_FIXED || m->actuator_gainprm[mjNGAIN * i] != 1.0 ||
        m->actuator_biastype[i] != mjBIAS_NONE)
      model_error(path, "actuator " + std::to_string(i) + " must be a gear-1 motor on joint " + std::to_string(i));
    q_min_[i] = m->jnt_range[2 * i];
    q_max_[i] = m->jnt_range[2 * i + 1];
  }
  tool_site_ = mj_name2id(m, mjOBJ_SITE, "tool");
  sensor_site_ = mj_name2id(m, mjOBJ_SITE, "ft_sensor");
  handle_body_ = mj_name2id(m, mjOBJ_BODY, "handle");
  const int force_sensor = mj_name2id(m, mjOBJ_SENSOR, "ft_force");
  const int torque_sensor = mj_name2id(m, mjOBJ_SENSOR, "ft_torque");
  if (tool_site_ < 0 || sensor_site_ < 0 || handle_body_ < 0)
    model_error(path, "needs sites 'tool', 'ft_sensor' and body 'handle'");
  if (force_sensor < 0 || torque_sensor < 0 || m->sensor_type[force_sensor] != mjSENS_FORCE ||
      m->sensor_type[torque_sensor] != mjSENS_TORQUE || m->sensor_objid[force_sensor] != sensor_site_ ||
      m->sensor_objid[torque_sensor] != sensor_site_)
    model_error(path, "needs force sensor 'ft_force' and torque sensor 'ft_torque' on site 'ft_sensor'");
  if (m->site_bodyid[tool_site_] != handle_body_ || m->site_bodyid[sensor_site_] != handle_body_)
    model_error(path, "sites 'tool' and 'ft_sensor' must belong to body 'handle'");
  const Eigen::Map<const Eigen::Vector4d> q_tool_site(m->site_quat + 4 * tool_site_);
  const Eigen::Map<const Eigen::Vector4d> q_sensor_site(m->site_quat + 4 * sensor_site_);
  if ((q_tool_site - q_sensor_site).norm() > 1e-9)
    model_error(path, "sites 'tool' and 'ft_sensor' must have the same orientation");
  force_adr_ = m->sensor_adr[force_sensor];
  torque_adr_ = m->sensor_adr[torque_sensor];

  // Geometry below the sensor, in the (common) sensor/tool site frame.
  const Quat q_handle_site(q_sensor_site[0], q_sensor_site[1], q_sensor_site[2], q_sensor_site[3]);
  const Mat3 r_site_handle = q_handle_site.toRotationMatrix().transpose();
  const Vec3 p_tool_handle = Eigen::Map<const Vec3>(m->site_pos + 3 * tool_site_);
  const Vec3 p_sensor_handle = Eigen::Map<const Vec3>(m->site_pos + 3 * sensor_site_);
  const Vec3 p_com_handle = Eigen::Map<const Vec3>(m->body_ipos + 3 * handle_body_);
  tool_from_sensor_ = r_site_handle * (p_tool_handle - p_sensor_handle);
  handle_cog_tool_ = r_site_handle * (p_com_handle - p_tool_handle);
  handle_mass_ = m->body_mass[handle_body_];

  timestep_ = m->opt.timestep;
  const double omega = 2.0 * std::numbers::pi * config_.servo_bandwidth_hz;
  // The servo is integrated explicitly at the physics step: keep omega * h well inside stability.
  if (!(omega * timestep_ < 0.5))
    throw std::invalid_argument("MujocoIiwaConfig.servo_bandwidth_hz: too high for the model timestep");
  kp_ = omega * omega;
  kd_ = 2.0 * config_.servo_damping_ratio * omega;

  const double margin = config_.joint_limit_margin_deg * kDegToRad;
  for (int i = 0; i < kIiwaJoints; ++i) {
    q_lo_[i] = q_min_[i] + margin;
    q_hi_[i] = q_max_[i] - margin;
    if (!(q_lo_[i] < q_hi_[i])) throw std::invalid_argument("MujocoIiwaConfig.joint_limit_margin_deg: too large");
    qd_max_[i] = config_.max_joint_speed_deg_s[static_cast<std::size_t>(i)] * kDegToRad;
    q_start_[i] = config_.q_start_deg[static_cast<std::size_t>(i)] * kDegToRad;
    if (q_start_[i] < q_min_[i] || q_start_[i] > q_max_[i])
      throw std::invalid_argument("MujocoIiwaConfig.q_start_deg: joint " + std::to_string(i + 1) +
                                  " outside its limits");
  }

  data_.reset(mj_makeData(m));
  ik_data_.reset(mj_makeData(m));
  if (!data_ || !ik_data_) model_error(path, "mj_makeData failed");
  reset_joints(q_start_);
}

MujocoIiwaPlant::~MujocoIiwaPlant() = default;

double MujocoIiwaPlant::time() const { return data_->time; }

JointVector MujocoIiwaPlant::joint_positions() const { return Eigen::Map<const JointVector>(data_->qpos); }
JointVector MujocoIiwaPlant::joint_velocities() const { return Eigen::Map<const JointVector>(data_->qvel); }

JointVector MujocoIiwaPlant::clamp_to_margin(const JointVector& q) const {
  return q.cwiseMax(q_lo_).cwiseMin(q_hi_);
}

void MujocoIiwaPlant::kinematics(const JointVector& q, Pose& tool_base, Jacobian* jacobian) const {
  const mjModel* m = model_.get();
  mjData* d = ik_data_.get();
  Eigen::Map<JointVector>(d->qpos) = q;
  mj_kinematics(m, d);
  tool_base = read_site_pose(d, tool_site_);
  if (jacobian != nullptr) {
    mj_comPos(m, d);  // mj_jacSite needs cdof and subtree_com
    Eigen::Matrix<double, 3, kIiwaJoints, Eigen::RowMajor> jac_linear, jac_angular;
    mj_jacSite(m, d, jac_linear.data(), jac_angular.data(), tool_site_);
    jacobian->topRows<3>() = jac_linear;
    jacobian->bottomRows<3>() = jac_angular;
  }
}

Pose MujocoIiwaPlant::forward_kinematics(const JointVector& q) const {
  Pose p;
  kinematics(q, p, nullptr);
  return p;
}

void MujocoIiwaPlant::solve_static_ik(const Pose& target, JointVector& q, double& position_error,
                                      double& orientation_error) const {
  const JointVector q_seed = q;
  const double lambda2 = config_.ik_damping * config_.ik_damping;
  Pose p;
  Jacobian jac;
  for (int it = 0;; ++it) {
    kinematics(q, p, &jac);
    Vec6 e;
    e.head<3>() = target.position - p.position;
    e.tail<3>() = rotation_error(target.orientation, p.orientation);
    position_error = e.head<3>().norm();
    orientation_error = e.tail<3>().norm();
    if (it >= config_.reset_ik_iterations ||
        (position_error < config_.reset_tolerance && orientation_error < config_.reset_tolerance))
      return;
    // Newton steps of bounded size (the linearisation only holds nearby): <= 0.1 m, <= 0.3 rad.
    const double scale = std::min({1.0, 0.1 / std::max(position_error, 1e-12), 0.3 / std::max(orientation_error, 1e-12)});
    const Eigen::LDLT<Mat6> solver(jac * jac.transpose() + lambda2 * Mat6::Identity());
    JointVector dq = jac.transpose() * solver.solve(scale * e);
    // First half: stay near the seed in the null space; second half: pure DLS to converge tightly.
    if (it < config_.reset_ik_iterations / 2) {
      const JointVector z = 0.1 * (q_seed - q);
      dq += z - jac.transpose() * solver.solve(jac * z);
    }
    q = clamp_to_margin(q + dq);
  }
}

void MujocoIiwaPlant::reset(const Pose& start) {
  if (!all_finite(start) || start.orientation.norm() < 0.5)
    throw std::invalid_argument("MujocoIiwaPlant::reset: non-finite or degenerate start pose");
  Pose target = start;
  target.orientation.normalize();

  // Seeds: the start configuration, and a small deterministic family around it: the start and its
  // mirrored elbow (A2, A4, A6 negated: the tool on the other side of the base), each with A3 turned
  // by 0 / +-90 deg, then turned about A1 toward the target and about A7 toward its heading.
  constexpr int kMaxSeeds = 7;
  JointVector seeds[kMaxSeeds];
  int num_seeds = 0;
  seeds[num_seeds++] = q_start_;
  if (target.position.head<2>().norm() > 1e-3) {
    const double target_azimuth = std::atan2(target.position.y(), target.position.x());
    for (int mirrored = 0; mirrored < 2; ++mirrored) {
      for (const double a3_offset : {0.0, 0.5 * std::numbers::pi, -0.5 * std::numbers::pi}) {
        JointVector q = q_start_;
        if (mirrored != 0) {
          q[1] = -q[1];
          q[3] = -q[3];
          q[5] = -q[5];
        }
        q[2] += a3_offset;
        const Vec3 p_seed = forward_kinematics(q).position;
        if (p_seed.head<2>().norm() > 1e-3)
          q[0] = wrap_angle(q[0] + target_azimuth - std::atan2(p_seed.y(), p_seed.x()));
        q = clamp_to_margin(q);
        // A7 turns the tool about its own z axis: take up the heading error about that axis.
        const Pose p_turned = forward_kinematics(q);
        const Vec3 z_tool = p_turned.orientation * Vec3::UnitZ();
        q[6] = wrap_angle(q[6] + rotation_error(target.orientation, p_turned.orientation).dot(z_tool));
        seeds[num_seeds++] = clamp_to_margin(q);
      }
    }
  }

  // Prefer a solution that reached the pose, and among those the one whose closest joint limit is
  // farthest away (relative to that joint's range): it leaves the most room to move.
  const auto limit_clearance = [this](const JointVector& q) {
    return ((q - q_min_).cwiseMin(q_max_ - q).cwiseQuotient(q_max_ - q_min_)).minCoeff();
  };
  JointVector best = q_start_;
  double best_pe = 0.0, best_oe = 0.0;
  double best_score = std::numeric_limits<double>::infinity();
  bool best_reached = false;
  for (int s = 0; s < num_seeds; ++s) {
    JointVector q = seeds[s];
    double pe = 0.0, oe = 0.0;
    solve_static_ik(target, q, pe, oe);
    const bool reached = pe < 1e-4 && oe < 1e-3;
    const double score = reached ? -limit_clearance(q) : pe + 0.1 * oe;
    if ((reached && !best_reached) || (reached == best_reached && score < best_score)) {
      best = q;
      best_pe = pe;
      best_oe = oe;
      best_score = score;
      best_reached = reached;
    }
  }
  reset_joints(best);
  reset_position_error_ = best_pe;
  reset_orientation_error_ = best_oe;
}

void MujocoIiwaPlant::reset_joints(const JointVector& q_rad) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const JointVector q = clamp_to_margin(q_rad);
  mj_resetData(m, d);
  Eigen::Map<JointVector>(d->qpos) = q;
  Eigen::Map<JointVector>(d->qvel).setZero();
  q_target_ = q;
  qd_target_.setZero();
  q_rest_ = q;
  speed_limited_steps_ = limit_clamped_steps_ = rejected_commands_ = 0;
  reset_position_error_ = reset_orientation_error_ = 0.0;
  hand_tool_ = Wrench{};

  // Evaluate once for the holding torques, then again so the sensor sees the robot held at rest.
  mj_forward(m, d);
  servo();
  mj_forward(m, d);
  read_state();
  pose_command_ = pose_;
  twist_command_ = Twist{};
  noise_.reset();
  read_sensor(0.0);
}

void MujocoIiwaPlant::command(const Pose& pose, const Twist& twist) {
  const double n = pose.orientation.norm();
  if (!all_finite(pose) || !twist.linear.allFinite() || !twist.angular.allFinite() || !(n > 0.5 && n < 2.0)) {
    ++rejected_commands_;
    return;
  }
  pose_command_.position = pose.position;
  pose_command_.orientation = pose.orientation.normalized();
  twist_command_ = twist;
}

void MujocoIiwaPlant::ik_update(double h) {
  // Differential IK on the joint targets (not the measured joints), as a position-controlled robot
  // does: q_target' = J# (v_cmd + K e) + N z, with the damped pseudo-inverse J# = J^T (J J^T + l^2 I)^-1
  // and e the error between the command and the tool pose at q_target.
  // The tool pose at q_target comes from the current state's kinematics (computed anyway by
  // mj_step1) to first order, p(q_t) = p(q) + J (q_t - q): the servo error is ~1e-4 rad, so the
  // neglected term is ~1e-8 m, and this saves a second kinematics pass per step.
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  Eigen::Matrix<double, 3, kIiwaJoints, Eigen::RowMajor> jac_linear, jac_angular;
  mj_jacSite(m, d, jac_linear.data(), jac_angular.data(), tool_site_);
  Jacobian jac;
  jac.topRows<3>() = jac_linear;
  jac.bottomRows<3>() = jac_angular;
  const Vec6 dx = jac * (q_target_ - Eigen::Map<const JointVector>(d->qpos));
  Pose p = read_site_pose(d, tool_site_);
  p.position += dx.head<3>();
  const Vec3 dw = dx.tail<3>();
  if (dw.norm() > 0.0) p.orientation = (Quat(Eigen::AngleAxisd(dw.norm(), dw.normalized())) * p.orientation).normalized();
  Vec6 v;
  v.head<3>() = twist_command_.linear + config_.ik_position_gain * (pose_command_.position - p.position);
  v.tail<3>() = twist_command_.angular +
                config_.ik_orientation_gain * rotation_error(pose_command_.orientation, p.orientation);
  const Eigen::LDLT<Mat6> solver(jac * jac.transpose() + config_.ik_damping * config_.ik_damping * Mat6::Identity());
  JointVector qd = jac.transpose() * solver.solve(v);

  // Null space (the arm's one redundant DOF): toward the rest posture, away from nearby limits.
  if (config_.ik_nullspace_gain > 0.0) {
    const double band = config_.ik_limit_band_deg * kDegToRad;
    JointVector z = config_.ik_nullspace_gain * (q_rest_ - q_target_);
    for (int i = 0; i < kIiwaJoints; ++i) {
      const double into_lo = (q_lo_[i] + band) - q_target_[i];
      const double into_hi = q_target_[i] - (q_hi_[i] - band);
      if (into_lo > 0.0) z[i] += 10.0 * config_.ik_nullspace_gain * into_lo;
      if (into_hi > 0.0) z[i] -= 10.0 * config_.ik_nullspace_gain * into_hi;
    }
    qd += z - jac.transpose() * solver.solve(jac * z);
  }

  // Joint speed limits: scale the whole vector, which keeps the Cartesian direction of motion.
  double scale = 1.0;
  for (int i = 0; i < kIiwaJoints; ++i)
    if (std::abs(qd[i]) > qd_max_[i]) scale = std::min(scale, qd_max_[i] / std::abs(qd[i]));
  if (scale < 1.0) {
    qd *= scale;
    ++speed_limited_steps_;
  }
  const JointVector q_free = q_target_ + h * qd;
  const JointVector q_new = clamp_to_margin(q_free);
  if (q_new != q_free) ++limit_clamped_steps_;
  qd_target_ = (q_new - q_target_) / h;
  q_target_ = q_new;
}

void MujocoIiwaPlant::servo() {
  // Computed torque: tau = M(q) (kp (q_t - q) + kd (q_t' - q')) + c(q, q') + g(q), so every joint
  // follows its target like a critically damped second-order system of the configured bandwidth.
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const JointVector q = Eigen::Map<const JointVector>(d->qpos);
  const JointVector qd = Eigen::Map<const JointVector>(d->qvel);
  JointVector acc = kp_ * (q_target_ - q) + kd_ * (qd_target_ - qd);
  // The IK limits the targets' speed, but a PD loop overshoots a velocity step by ~13 %: guard the
  // joint speeds here too (as the robot's speed monitoring would), |q' + h q''| <= q'_max.
  for (int i = 0; i < kIiwaJoints; ++i)
    acc[i] = std::clamp(acc[i], (-qd_max_[i] - qd[i]) / timestep_, (qd_max_[i] - qd[i]) / timestep_);
  JointVector tau;
  mj_mulM(m, d, tau.data(), acc.data());
  Eigen::Map<JointVector>(d->ctrl) = tau + Eigen::Map<const JointVector>(d->qfrc_bias);
}

void MujocoIiwaPlant::apply_hand_wrench(const Wrench& hand) {
  // xfrc_applied acts at the body's centre of mass: move the torque from the tool point there,
  // tau_com = tau_tool + (p_tool - p_com) x f.
  mjData* d = data_.get();
  const Vec3 p_tool = Eigen::Map<const Vec3>(d->site_xpos + 3 * tool_site_);
  const Vec3 p_com = Eigen::Map<const Vec3>(d->xipos + 3 * handle_body_);
  Eigen::Map<Vec3>(d->xfrc_applied + 6 * handle_body_) = hand.force;
  Eigen::Map<Vec3>(d->xfrc_applied + 6 * handle_body_ + 3) = hand.torque + (p_tool - p_com).cross(hand.force);
}

void MujocoIiwaPlant::step(double dt, const Wrench& hand_wrench_base) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  const Wrench hand = all_finite(hand_wrench_base) ? hand_wrench_base : Wrench{};
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const long n = std::max(1L, std::lround(dt / timestep_));
  // The data's derived quantities (kinematics, M, bias) are always those of the current state:
  // mj_step1 runs after each integration, so pose(), the IK and the servo never see a stale step.
  for (long k = 0; k < n; ++k) {
    ik_update(timestep_);
    servo();
    apply_hand_wrench(hand);
    mj_step2(m, d);
    mj_step1(m, d);
  }
  read_state();
  const Mat3 r_tool_base = pose_.orientation.toRotationMatrix().transpose();
  hand_tool_ = Wrench{r_tool_base * hand.force, r_tool_base * hand.torque};
  read_sensor(static_cast<double>(n) * timestep_);
}

void MujocoIiwaPlant::read_state() {
  const mjData* d = data_.get();
  pose_ = read_site_pose(d, tool_site_);
  mjtNum velocity[6];  // [angular; linear], world orientation, at the site
  mj_objectVelocity(model_.get(), d, mjOBJ_SITE, tool_site_, velocity, 0);
  twist_.angular = Vec3(velocity[0], velocity[1], velocity[2]);
  twist_.linear = Vec3(velocity[3], velocity[4], velocity[5]);
}

void MujocoIiwaPlant::read_sensor(double dt) {
  const mjData* d = data_.get();
  const Mat3 r_tool_base = pose_.orientation.toRotationMatrix().transpose();
  Wrench true_tool;
  if (config_.sensor.kind == SensorModel::Kind::ForceTorqueSensor) {
    // MuJoCo reports what the flange exerts on the handle, about the sensor site; the sensor reads the
    // opposite (what the handle and hand load it with). Then about the tool point:
    // tau_tool = tau_sensor + (p_sensor - p_tool) x f.
    const Vec3 force = -Eigen::Map<const Vec3>(d->sensordata + force_adr_);
    const Vec3 torque_sensor = -Eigen::Map<const Vec3>(d->sensordata + torque_adr_);
    true_tool.force = force;
    true_tool.torque = torque_sensor - tool_from_sensor_.cross(force);
    if (!config_.sensor_sees_handle_load) {
      const Vec3 weight_tool = r_tool_base * (handle_mass_ * Eigen::Map<const Vec3>(model_->opt.gravity));
      true_tool.force -= weight_tool;
      true_tool.torque -= handle_cog_tool_.cross(weight_tool);
    }
  } else {
    // The robot's own estimate: the hand wrench (its load data compensates the handle) plus a
    // pose-dependent model error; larger white noise comes from noise_model_for().
    const Wrench error_base = joint_torque_estimate_error(joint_positions(), config_.sensor.estimate_error,
                                                          config_.sensor.estimate_torque_error);
    true_tool.force = hand_tool_.force + r_tool_base * error_base.force;
    true_tool.torque = hand_tool_.torque + r_tool_base * error_base.torque;
  }
  sensed_ = noise_.measure(dt, true_tool);
}

}  // namespace sharc::sim
