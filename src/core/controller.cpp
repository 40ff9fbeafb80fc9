#include "sharc/controller.hpp"

#include "sharc/config_error.hpp"
#include "sharc/filters.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

void ControllerConfig::validate() const {
  validate_parameters(*this, "");
  wrench.validate();
  admittance.validate(period);
  motion.validate();
  intention.validate();
  targets.validate();
  target_learning.validate();
  shared.validate();
  tank.validate();
  safety.validate(period);
}

namespace {
const ControllerConfig& validated(const ControllerConfig& config) {
  config.validate();
  return config;
}
}  // namespace

Controller::Controller(const ControllerConfig& config, std::optional<MlpModel> model)
    : config_(validated(config)),
      wrench_(config_.wrench),
      intention_(config_.intention, std::move(model)),
      decision_(config_.targets, config_.shared, intention_),
      motion_(config_.motion),
      blender_(config_.shared.transition_time),
      latch_(config_.safety),
      variable_(config_.admittance.law, config_.admittance.duchaine, config_.admittance.lecours,
                config_.admittance.mass, config_.admittance.damping),
      tank_(config_.tank),
      dwell_(config_.target_learning),
      own_store_(config_.target_learning),
      mass_previous_(config_.admittance.mass) {
  given_count_ = config_.targets.candidates.size();  // at most kMaxCandidates: validated
  std::copy(config_.targets.candidates.begin(), config_.targets.candidates.end(), given_.begin());
  (void)own_store_.load(config_.targets.learned);  // validated
  if (config_.targets.source != TargetSource::Given) refresh_candidates();
}

void Controller::initialise(const Pose& pose) noexcept {
  state_ = CompliantState{};
  state_.position = pose.position;
  state_.orientation = pose.orientation.normalized();
  motion_.reset(pose.position);
  blender_.reset();
  desired_command_ = DesiredMotion{pose.position, Vec3::Zero(), Vec3::Zero()};
  decision_.clear(pose.position);
  operator_wrench_base_ = Wrench{};
  mode_ = Mode::Idle;
  tracking_error_ = 0.0;
  latch_.reset();
  wrench_.reset();
  variable_.reset();
  mass_previous_ = config_.admittance.mass;
  tank_.reset();
  initialised_ = true;
}

void Controller::reset(const Pose& pose) noexcept {
  counters_ = Counters{};
  tank_.reset_counters();
  port_energy_ = 0.0;
  decision_.reset(pose.position);
  dwell_.reset();
  if (all_finite(pose) && pose.orientation.norm() > 0.5) {
    initialise(pose);
  } else {
    initialised_ = false;
  }
}

bool Controller::set_candidates(std::span<const Vec3> positions) noexcept {
  if (config_.targets.source == TargetSource::Given) {
    if (!decision_.set_candidates(positions, state_.position)) return false;
  } else if (positions.size() > kMaxCandidates ||
             !std::all_of(positions.begin(), positions.end(), [](const Vec3& p) {
               return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxCandidateCoordinate;
             })) {
    return false;
  }
  given_count_ = positions.size();
  std::copy(positions.begin(), positions.end(), given_.begin());
  if (config_.targets.source != TargetSource::Given) refresh_candidates();
  return true;
}

void Controller::attach_target_store(LearnedTargetStore* store) noexcept {
  attached_store_ = store;
  if (config_.targets.source != TargetSource::Given) refresh_candidates();
}

bool Controller::teach_target() noexcept {
  if (!has_measured_ || !store().teach(last_measured_)) return false;
  if (config_.targets.source != TargetSource::Given) refresh_candidates();
  return true;
}

void Controller::forget_learned_targets() noexcept {
  store().clear();
  if (config_.targets.source != TargetSource::Given) refresh_candidates();
}

void Controller::refresh_candidates() noexcept {
  std::size_t n = 0;
  if (config_.targets.source != TargetSource::Learned)
    for (std::size_t i = 0; i < given_count_; ++i) merged_[n++] = given_[i];
  if (config_.targets.source != TargetSource::Given)
    n += store().candidates(std::span<Vec3>(merged_.data() + n, merged_.size() - n));
  (void)decision_.set_candidates(std::span<const Vec3>(merged_.data(), n), state_.position);  // checked on entry
  store_revision_ = store().revision();
}

void Controller::learn_targets(double dt, const Vec3& position_measured, double force_measured, bool ok) noexcept {
  if (config_.targets.source == TargetSource::Given) return;
  LearnedTargetStore& places = store();
  const bool dwelled = dwell_.update(dt, position_measured, force_measured, ok);
  if (dwelled) (void)places.record_dwell(dwell_.dwell_position());
  if (ok) places.advance(dt);
  // Refreshing restarts the decision: only at a dwell (the robot stands, as between two actions) or
  // while nothing is selected, never under a target being executed.
  if (places.revision() != store_revision_ && (dwelled || decision_.selected() < 0)) refresh_candidates();
}

bool Controller::select_target(int index) noexcept { return decision_.select(index, state_.position); }

void Controller::clear_target() noexcept { decision_.clear(state_.position); }

void Controller::set_shared_enabled(bool enabled) noexcept { decision_.set_shared_enabled(enabled, state_.position); }

bool Controller::request_tare() noexcept {
  if (!initialised_) return true;  // initialise() tares anyway (when configured)
  if (config_.wrench.tare_samples == 0) return true;  // taring disabled: nothing to do
  if (!wrench_.taring() && wrench_.force_filtered_base().norm() > config_.safety.release_force) return false;
  wrench_.request_tare();
  latch_.await_release();  // the new zero is checked like the first one
  return true;
}

bool Controller::check(const Input& input, double& dt) const noexcept {
  const bool dt_ok = std::isfinite(input.dt) && input.dt > 0.0 && input.dt <= config_.safety.max_dt;
  const bool pose_ok = all_finite(input.pose_measured) &&
                       std::abs(input.pose_measured.orientation.norm() - 1.0) < 0.1;
  const bool age_ok = std::isfinite(input.sample_age) && input.sample_age >= 0.0;
  if (dt_ok && pose_ok && age_ok && all_finite(input.wrench_sensor)) {
    dt = input.dt;
    return true;
  }
  // A hold still needs a step to decelerate over: the time that really elapsed when dt itself is usable
  // (capped at max_dt, like any stalled step), so the braking stays within max_acceleration for any
  // spacing of cycles; the nominal period only when dt is not a time at all.
  dt = std::isfinite(input.dt) && input.dt > 0.0 ? std::min(input.dt, config_.safety.max_dt) : config_.period;
  return false;
}

Status Controller::update(const Input& input, Output& output) noexcept {
  ++counters_.cycles;
  // 1. Check the input; the first valid one initialises X_c at the measured pose.
  double dt = config_.period;
  const bool valid = check(input, dt);
  if (!valid) ++counters_.invalid_inputs;
  if (!initialised_) {
    if (!valid) {
      fill_output(output, Status::InvalidInput);
      return Status::InvalidInput;
    }
    initialise(input.pose_measured);
  }

  // 2. Wrench preprocessing, for fresh valid samples only (a stale one would be filtered in again).
  Findings findings;
  findings.invalid_input = !valid;
  findings.stale = valid && input.sample_age > config_.safety.stale_timeout;
  Wrench w_op{};
  if (valid && !findings.stale) {
    // A slightly non-unit quaternion would scale the rotated force (and weaken the overload check).
    w_op = wrench_.update(dt, input.wrench_sensor, input.pose_measured.orientation.normalized());
    findings.taring = wrench_.taring();
    findings.force = wrench_.force_filtered_base().norm();
    // The robot is commanded X_c; one that does not follow (a joint limit, a collision, a slow inner
    // loop) must not diverge from the command unseen.
    tracking_error_ = (input.pose_measured.position - state_.position).norm();
    findings.tracking_error = tracking_error_;
  }

  // 3. Supervise: the safety latch. Any status but Ok holds the robot and ignores the force.
  Latch tripped = Latch::None;
  bool released = false;
  Status status = latch_.supervise(dt, findings, tripped, released);
  if (tripped == Latch::StaleSensor) ++counters_.stale_events;
  if (tripped == Latch::ProtectiveStop) ++counters_.protective_stops;
  if (tripped == Latch::TrackingError) ++counters_.tracking_holds;
  // Re-synchronise to the robot: the command follows the measured pose (inside the workspace box) while
  // the hold decelerates, or when the robot is again beyond the limit, instead of pulling the arm toward
  // where it could not go. At rest the command stays: following the measurement every cycle would let an
  // inner loop's sag drift the arm without end, and a tool that turns with it shifts the sensor's
  // gravity load until the release threshold is never met.
  if (latch_.latch() == Latch::TrackingError && valid) {
    constexpr double kRestSpeed = 1e-9;  // [m/s], [rad/s]: the hold's deceleration ends at zero
    const bool hold_moving =
        state_.velocity.norm() > kRestSpeed || state_.angular_velocity.norm() > kRestSpeed;
    if (hold_moving || findings.tracking_error > config_.safety.tracking_error_limit) {
      state_.position = input.pose_measured.position.cwiseMax(config_.safety.workspace_min)
                            .cwiseMin(config_.safety.workspace_max);
      state_.orientation = input.pose_measured.orientation.normalized();
      motion_.reset(state_.position);
    }
  }
  if (released) decision_.clear(state_.position);

  // 4. Decide (Algorithm 1, Sec. 6): mode and X_t.
  const Vec3 x_c = state_.position;
  if (status == Status::Ok) {
    // The motion the operator's force alone induces through the admittance (its free-motion speed), with
    // the damping the law has been applying (the nominal one for the constant law).
    const Vec3 operator_velocity =
        clamp_norm(w_op.force.cwiseQuotient(variable_.damping().cwiseMax(1e-6)), config_.safety.max_velocity);
    decision_.update(DecisionInput{dt, x_c, w_op.force, operator_velocity}, intention_);
  } else {
    w_op = Wrench{};
    decision_.hold(x_c);
  }
  Mode mode = decision_.mode();
  // An empty energy tank: the autonomy fades to passive (the switch below starts the Eq. 7 blend).
  if (tank_.depleted() && mode != Mode::Hold) mode = Mode::Passive;

  // 5. Motion generator (Eq. 3-5); passive and hold: Xd'' = Xd' = 0, X_d = X_c.
  if (mode == Mode::Passive || mode == Mode::Hold) {
    motion_.make_passive(x_c);
  } else {
    motion_.step(dt, decision_.x_target(), x_c);
  }
  const DesiredMotion& raw = motion_.desired();

  // 6. Blend (Eq. 7) on every mode switch.
  if (mode != mode_) blender_.start(desired_command_.velocity, raw.velocity);
  desired_command_ = raw;
  if (mode != Mode::Hold) blender_.apply(dt, desired_command_.velocity, desired_command_.acceleration);

  // 7. Admittance (Eq. 6); a hold decelerates to rest within the limits instead.
  Vec3 acceleration_request, alpha_request;
  Vec3 autonomy_force = Vec3::Zero();  // M X_d'' + D X_d' - K (X_c - X_d), as far as the tank admits it
  if (status == Status::Ok) {
    // The law's damping and mass for this cycle, from the force and the motion so far.
    variable_.update(dt, w_op.force, state_.velocity, state_.acceleration);
    const double mass_work = guard_mass();
    const Vec3& m = variable_.mass();
    acceleration_request = admittance_acceleration(m, variable_.damping(), config_.admittance.stiffness, state_,
                                                   desired_command_, w_op.force);
    // What X_d adds to Eq. 6, X_d'' + (D X_d' - K (X_c - X_d)) / M: the autonomy's share, F_a / M.
    const Vec3 autonomy =
        desired_command_.acceleration +
        (variable_.damping().cwiseProduct(desired_command_.velocity) -
         config_.admittance.stiffness.cwiseProduct(state_.position - desired_command_.position))
            .cwiseQuotient(m);
    // The level must pay for the autonomy's work: checked when depleted, or when this step's work could
    // exceed what the level holds after the mass change guard_mass() let through (|F_a| |v_bar| dt,
    // |v_bar| <= |X_c'| + a_max dt).
    const double work_bound = dt * m.cwiseProduct(autonomy).norm() *
                              (state_.velocity.norm() + config_.safety.max_acceleration * dt);
    double share = 1.0;
    if (tank_.enabled() && (tank_.depleted() || tank_.level() - mass_work < work_bound)) {
      const Vec3 operator_part = acceleration_request - autonomy;  // the hand and the damper
      share = admissible_autonomy(operator_part, autonomy, w_op.force, dt);
      if (share < 1.0) acceleration_request = operator_part + share * autonomy;
    }
    autonomy_force = share * m.cwiseProduct(autonomy);
    alpha_request = rotational_acceleration(config_.admittance, state_, w_op.torque, dt);
  } else {
    // The force the law was following is gone: start again from the nominal admittance.
    variable_.reset();
    mass_previous_ = config_.admittance.mass;
    acceleration_request = -state_.velocity / dt;
    alpha_request = -state_.angular_velocity / dt;
  }
  mode_ = mode;
  operator_wrench_base_ = w_op;

  // 8. Safety envelope, then integration of the limited state; the energy tank books the step taken.
  const Vec3 velocity_before = state_.velocity;
  if (!envelope(acceleration_request, alpha_request, dt, status)) status = Status::NonFiniteRecovered;
  if (status == Status::Ok) {
    const EnergyTank::Flows flows =
        step_flows(velocity_before, state_.velocity, state_.acceleration, w_op.force, autonomy_force);
    tank_.integrate(dt, flows, w_op.force.norm());
    counters_.tank_depletions = tank_.depletions();
    mass_previous_ = variable_.mass();
    port_energy_ -= dt * w_op.force.dot(0.5 * (velocity_before + state_.velocity));
  }
  if (valid) {
    last_measured_ = input.pose_measured.position;
    has_measured_ = true;
  }
  learn_targets(dt, input.pose_measured.position, findings.force, valid && status == Status::Ok);
  fill_output(output, status);
  return status;
}

double Controller::guard_mass() noexcept {
  if (!tank_.enabled()) return 0.0;
  const Vec3 v2 = state_.velocity.cwiseProduct(state_.velocity);
  const double work = 0.5 * (variable_.mass() - mass_previous_).dot(v2);
  if (work <= 0.0 || tank_.level() - work >= 0.0) return std::max(0.0, work);
  for (int i = 0; i < 3; ++i)
    if (variable_.mass()[i] > mass_previous_[i]) variable_.hold_mass(i, mass_previous_[i]);
  return std::max(0.0, 0.5 * (variable_.mass() - mass_previous_).dot(v2));
}

EnergyTank::Flows Controller::step_flows(const Vec3& v_before, const Vec3& v_after, const Vec3& a,
                                         const Vec3& force_base, const Vec3& autonomy_force) const noexcept {
  const Vec3& m = variable_.mass();
  const Vec3 v_bar = 0.5 * (v_before + v_after);
  // What neither the hand nor the autonomy explains of M a: the damper, and the envelope's limiting.
  const Vec3 rest = m.cwiseProduct(a) - force_base - autonomy_force;
  return EnergyTank::Flows{-rest.dot(v_bar), autonomy_force.dot(v_bar),
                           0.5 * (m - mass_previous_).dot(v_before.cwiseProduct(v_before))};
}

double Controller::admissible_autonomy(const Vec3& operator_part, const Vec3& autonomy, const Vec3& force_base,
                                       double dt) const noexcept {
  // The level after the step the envelope would take with a share s of the autonomy.
  const auto level = [&](double s) {
    const LimitedStep step = limit_translation(config_.safety, state_.position, state_.velocity,
                                               operator_part + s * autonomy, dt);
    const Vec3 autonomy_force = s * variable_.mass().cwiseProduct(autonomy);
    return tank_.level_after(dt, step_flows(state_.velocity, step.velocity, step.acceleration, force_base,
                                            autonomy_force));
  };
  const double full = level(1.0);
  if (full >= 0.0) return 1.0;
  const double none = level(0.0);
  if (!(none > 0.0)) return 0.0;
  const double share = std::clamp(none / (none - full), 0.0, 1.0);  // linear between the two
  return level(share) >= 0.0 ? share : 0.0;
}

bool Controller::envelope(const Vec3& acceleration_request, const Vec3& alpha_request, double dt,
                          Status status) noexcept {
  const CompliantState previous = state_;
  const LimitedStep step = limit_translation(config_.safety, state_.position, state_.velocity,
                                             acceleration_request, dt);
  state_.velocity = step.velocity;
  state_.acceleration = step.acceleration;
  // The braking keeps the box; this guard only stops rounding from carrying the robot further out
  // than it already is (a robot started outside the box may move only inward, without a jump).
  const Vec3 position_next = state_.position + step.velocity * dt;
  state_.position = position_next.cwiseMax(config_.safety.workspace_min.cwiseMin(state_.position))
                        .cwiseMin(config_.safety.workspace_max.cwiseMax(state_.position));
  const Vec3 alpha = clamp_norm(alpha_request, config_.safety.max_angular_acceleration);
  const Vec3 omega = clamp_norm(state_.angular_velocity + alpha * dt, config_.safety.max_angular_velocity);
  const bool rot_saturated = (omega - (state_.angular_velocity + alpha_request * dt)).squaredNorm() > 1e-24;
  state_.angular_velocity = omega;
  state_.orientation = integrate_orientation(state_.orientation, omega, dt);
  saturated_ = step.saturated || (status == Status::Ok && rot_saturated);
  if (saturated_ && status == Status::Ok) ++counters_.saturated_cycles;

  // Last line of defence: nothing non-finite ever leaves the controller.
  if (!(state_.position.allFinite() && state_.velocity.allFinite() && state_.acceleration.allFinite() &&
        all_finite(state_.orientation) && state_.angular_velocity.allFinite())) {
    // Back to the last good state, then one hold step from it: decelerating within the limits keeps
    // the command continuous (zeroing the velocity would be an unbounded acceleration).
    state_ = previous;
    const LimitedStep hold = limit_translation(config_.safety, state_.position, state_.velocity,
                                               -state_.velocity / dt, dt);
    state_.velocity = hold.velocity;
    state_.acceleration = hold.acceleration;
    state_.position += hold.velocity * dt;
    state_.angular_velocity =
        state_.angular_velocity -
        clamp_norm(state_.angular_velocity / dt, config_.safety.max_angular_acceleration) * dt;
    state_.orientation = integrate_orientation(state_.orientation, state_.angular_velocity, dt);
    motion_.make_passive(state_.position);
    desired_command_ = motion_.desired();
    blender_.reset();
    ++counters_.nonfinite_recoveries;
    return false;
  }
  return true;
}

void Controller::fill_output(Output& out, Status status) noexcept {
  out.pose_command.position = state_.position;
  out.pose_command.orientation = state_.orientation;
  out.twist_command.linear = state_.velocity;
  out.twist_command.angular = state_.angular_velocity;
  out.acceleration_command = state_.acceleration;
  out.force_base = operator_wrench_base_.force;
  out.force_measured_base = wrench_.taring() ? Vec3::Zero() : wrench_.force_filtered_base();
  out.latch = latch_.latch();
  out.release_elapsed = latch_.release_elapsed();
  out.x_target = decision_.x_target();
  out.mode = mode_;
  out.selected_target = decision_.selected();
  out.reached_target = decision_.reached();
  out.guidance = decision_.guidance();
  out.tracking_error = tracking_error_;
  out.desired_velocity = desired_command_.velocity;
  out.damping = variable_.damping();
  out.mass = variable_.mass();
  out.tank_level = tank_.level();
  out.tank_depleted = tank_.depleted();
  out.port_energy = port_energy_;
  out.saturated = saturated_;
  out.candidates = decision_.candidates().states();
  out.num_classes = intention_.num_classes();
  const DecisionCounters& d = decision_.counters();
  counters_.targets_selected = d.targets_selected;
  counters_.targets_reached = d.targets_reached;
  counters_.decision_restarts = d.decision_restarts;
  counters_.target_switches = d.target_switches;
  counters_.targets_released = d.targets_released;
  counters_.overrides = d.overrides;
  out.counters = counters_;
  out.status = status;

  const int shown = decision_.reported_candidate(intention_);
  out.features_target = shown;
  const ClassificationState* state = nullptr;
  if (decision_.selected() >= 0) {
    state = &decision_.executed();
  } else if (shown >= 0) {
    state = &out.candidates[static_cast<std::size_t>(shown)].classification;
  }
  if (state != nullptr) {
    out.features = state->features;
    out.posteriors = state->posteriors;
    out.behaviour = state->behaviour;
  } else {
    out.features = Features{.force_norm = operator_wrench_base_.force.norm(), .angle = kUndefinedAngle, .distance = 0.0};
    out.posteriors = Posteriors{};
    out.behaviour = Behaviour::None;
  }
}

}  // namespace sharc
