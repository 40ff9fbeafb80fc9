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
std::shared_ptr<const ControllerConfig> validated(const ControllerConfig& config) {
  config.validate();
  return std::make_shared<const ControllerConfig>(config);
}
}  // namespace

Controller::Controller(const ControllerConfig& config, std::optional<MlpModel> model)
    : config_(validated(config)),
      wrench_(config_->wrench),
      intention_(config_->intention, std::move(model)),
      decision_(config_->targets, config_->shared, intention_),
      motion_(config_->motion),
      blender_(config_->shared.transition_time),
      latch_(config_->safety),
      trail_(config_->safety.tracking_lag),
      variable_(config_->admittance.law, config_->admittance.duchaine, config_->admittance.lecours,
                config_->admittance.mass, config_->admittance.damping),
      guard_(config_->tank, config_->admittance.mass),
      safety_(config_->safety),
      live_(LiveParameters::of(*config_)),
      mailbox_(live_),
      dwell_(config_->target_learning),
      own_store_(config_->target_learning) {
  given_count_ = config_->targets.candidates.size();  // at most kMaxCandidates: validated
  std::copy(config_->targets.candidates.begin(), config_->targets.candidates.end(), given_.begin());
  (void)own_store_.load(config_->targets.learned);  // validated
  if (config_->targets.source != TargetSource::Given) refresh_candidates();
}

std::string Controller::set_live(std::string_view name, double value) {
  return stage_live([&](LiveParameters& p) { return set_live_value(p, name, value); });
}
std::string Controller::set_live(std::string_view name, const Vec3& value) {
  return stage_live([&](LiveParameters& p) { return set_live_value(p, name, value); });
}
std::string Controller::set_live(std::string_view name, bool value) {
  return stage_live([&](LiveParameters& p) { return set_live_value(p, name, value); });
}

LiveParameters Controller::live() const noexcept {
  LiveParameters in_force = live_;
  in_force.mass = variable_.mass_nominal();
  in_force.damping = variable_.damping_nominal();
  in_force.max_velocity = safety_.max_velocity;
  in_force.shared = decision_.shared_enabled();  // set_shared_enabled() switches it too
  in_force.max_acceleration = safety_.max_acceleration;
  return in_force;
}

void Controller::take_live() noexcept {
  if (!mailbox_->pending()) return;
  LiveParameters next;
  if (mailbox_->take(next)) apply_live(next);
}

void Controller::apply_live(const LiveParameters& next) noexcept {
  const bool shared_changed = next.shared != live_.shared;
  live_ = next;
  DuchaineConfig duchaine = variable_.duchaine();
  duchaine.alpha = next.duchaine_alpha;
  duchaine.damping_min = next.duchaine_damping_min;
  duchaine.damping_max = next.duchaine_damping_max;
  LecoursConfig lecours = variable_.lecours();
  lecours.alpha = next.lecours_alpha;
  lecours.damping_min = next.lecours_damping_min;
  lecours.damping_max = next.lecours_damping_max;
  variable_.set_gains(duchaine, lecours);
  intention_.set_thresholds(next.posterior_time_constant, next.decision_margin, next.no_contact_time);
  decision_.set_thresholds({next.decision_time, next.belief_select, next.belief_switch, next.belief_release});
  // Raised: at once (never above the start-up limits, check_live). Lowered: as the motion allows.
  if (next.max_acceleration >= safety_.max_acceleration) safety_.max_acceleration = next.max_acceleration;
  if (next.max_velocity >= safety_.max_velocity) safety_.max_velocity = next.max_velocity;
  if (shared_changed) set_shared_enabled(next.shared);
  admittance_ramp_ = true;
}

void Controller::lower_acceleration_limit() noexcept {
  if (safety_.max_acceleration <= live_.max_acceleration) return;
  // The wall limiter keeps each axis under the braking curve v^2 <= 2 (a / sqrt(3)) d of the limit in
  // force; a lower limit taken at once would put a motion near a wall above its curve, and the limiter
  // would stop it within a cycle (160 m/s^2 from 0.18 m/s 1 cm before a wall, limit lowered to 0.05).
  // The limit comes down only as far as every axis stays under the lower curve: at once where the motion
  // allows it, else as the motion brakes or turns away.
  double needed = live_.max_acceleration;
  for (int i = 0; i < 3; ++i) {
    const double v = state_.velocity[i];
    if (v == 0.0) continue;
    const double d = v > 0.0 ? safety_.workspace_max[i] - state_.position[i] : state_.position[i] - safety_.workspace_min[i];
    needed = std::max(needed, d > 0.0 ? std::sqrt(3.0) * v * v / (2.0 * d) : safety_.max_acceleration);
  }
  safety_.max_acceleration = std::min(safety_.max_acceleration, needed);
}

void Controller::lower_speed_limit(double dt) noexcept {
  if (safety_.max_velocity <= live_.max_velocity) return;
  // Above the speed the limit comes down at once; from there it follows the speed down at half the
  // acceleration limit, so the envelope brakes within max_acceleration (no jump in X_c').
  const double following = state_.velocity.norm() - 0.5 * safety_.max_acceleration * dt;
  safety_.max_velocity = std::max(live_.max_velocity, std::min(safety_.max_velocity, following));
}

void Controller::step_admittance_toward(double dt, const Vec3& force_base) noexcept {
  // The rule: each cycle the in-force (M, D) moves to the point (M, D) + s (target - (M, D)), s in
  // [0, 1] as large as possible, at which the admittance's request (Eq. 6 with the nominal M and D)
  // stays within what the parameters of the previous cycle ask on this cycle's state, or within 0.9
  // of the envelope's acceleration and speed limits. An instant change that fits is taken at once
  // (s = 1); one that would have the envelope brake or cap the motion comes in as the motion allows.
  // Along the way D / M lies between its values at both ends, so D tau / M < 1 holds throughout.
  const Vec3 m0 = variable_.mass_nominal();
  const Vec3 d0 = variable_.damping_nominal();
  if (m0 == live_.mass && d0 == live_.damping) {
    admittance_ramp_ = false;
    return;
  }
  constexpr double kShare = 0.9;
  const Vec3& k = config_->admittance.stiffness;
  const auto ask = [&](const Vec3& m, const Vec3& d) {
    return admittance_acceleration(m, d, k, state_, desired_command_, force_base);
  };
  const Vec3 a_now = ask(m0, d0);
  const double a_allowed = std::max(a_now.norm(), kShare * safety_.max_acceleration);
  const double v_allowed = std::max((state_.velocity + a_now * dt).norm(), kShare * safety_.max_velocity);
  const auto fits = [&](double s) {
    const Vec3 a = ask(m0 + s * (live_.mass - m0), d0 + s * (live_.damping - d0));
    return a.norm() <= a_allowed && (state_.velocity + a * dt).norm() <= v_allowed;
  };
  if (fits(1.0)) {
    variable_.set_nominal(live_.mass, live_.damping);
    return;
  }
  double lo = 0.0, hi = 1.0;  // fits(lo), !fits(hi)
  for (int i = 0; i < 12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  variable_.set_nominal(m0 + lo * (live_.mass - m0), d0 + lo * (live_.damping - d0));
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
  force_history_ = ForceHistory{};
  mode_ = Mode::Idle;
  tracking_error_ = 0.0;
  trail_.reset(pose.position);
  latch_.reset();
  wrench_.reset();
  variable_.reset();
  guard_.reset(variable_.mass_nominal());
  initialised_ = true;
}

void Controller::reset(const Pose& pose) noexcept {
  counters_ = Counters{};
  guard_.reset_counters();
  decision_.reset(pose.position);
  dwell_.reset();
  dwell_.resume(store().pending_stop());  // the stop the robot stands in is still the operator's
  if (all_finite(pose) && pose.orientation.norm() > 0.5) {
    initialise(pose);
  } else {
    initialised_ = false;
  }
}

bool Controller::set_candidates(std::span<const Vec3> positions) noexcept {
  if (config_->targets.source == TargetSource::Given) {
    if (!decision_.set_candidates(positions, state_.position)) return false;
  } else if (positions.size() > kMaxCandidates ||
             !std::all_of(positions.begin(), positions.end(), [](const Vec3& p) {
               return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxCandidateCoordinate;
             })) {
    return false;
  }
  given_count_ = positions.size();
  std::copy(positions.begin(), positions.end(), given_.begin());
  if (config_->targets.source != TargetSource::Given) refresh_candidates();
  return true;
}

void Controller::attach_target_store(LearnedTargetStore* store) noexcept {
  attached_store_ = store;
  dwell_.resume(this->store().pending_stop());
  if (config_->targets.source != TargetSource::Given) refresh_candidates();
}

bool Controller::teach_target() noexcept {
  if (!has_measured_ || !store().teach(last_measured_)) return false;
  if (config_->targets.source != TargetSource::Given) refresh_candidates();
  return true;
}

void Controller::forget_learned_targets() noexcept {
  store().clear();
  dwell_.reset(false);  // nor the stop in progress: the next place starts after the robot moves
  if (config_->targets.source != TargetSource::Given) refresh_candidates();
}

void Controller::refresh_candidates() noexcept {
  std::size_t n = 0;
  if (config_->targets.source != TargetSource::Learned)
    for (std::size_t i = 0; i < given_count_; ++i) merged_[n++] = given_[i];
  if (config_->targets.source != TargetSource::Given)
    n += store().candidates(std::span<Vec3>(merged_.data() + n, merged_.size() - n));
  (void)decision_.set_candidates(std::span<const Vec3>(merged_.data(), n), state_.position);  // checked on entry
  store_revision_ = store().revision();
}

void Controller::learn_targets(double dt, const Pose& measured, bool valid, double force_measured, bool ok) noexcept {
  if (valid) {  // teach_target()'s pose
    last_measured_ = measured.position;
    has_measured_ = true;
  }
  if (config_->targets.source == TargetSource::Given) return;
  LearnedTargetStore& places = store();
  const DwellEvents events = dwell_.update(dt, measured.position, force_measured, ok);
  if (events.visit) (void)places.record_dwell(events.left_position);
  places.keep_pending_stop(dwell_.pending_stop());
  if (ok) places.advance(dt);
  // Refreshing restarts the decision: only at a stop (the robot stands, as between two actions) or
  // while nothing is selected, never under a target being executed.
  if (places.revision() != store_revision_ && (events.stopped || decision_.selected() < 0)) refresh_candidates();
}

bool Controller::select_target(int index) noexcept {
  const bool selected = decision_.select(index, state_.position);
  note_decision_events();
  return selected;
}

void Controller::clear_target() noexcept { decision_.clear(state_.position); }

void Controller::set_shared_enabled(bool enabled) noexcept { decision_.set_shared_enabled(enabled, state_.position); }

bool Controller::request_tare() noexcept {
  if (!initialised_) return true;  // initialise() tares anyway (when configured)
  if (config_->wrench.tare_samples == 0) return true;  // taring disabled: nothing to do
  if (!wrench_.taring() && wrench_.force_filtered_base().norm() > safety_.release_force) return false;
  wrench_.request_tare();
  latch_.await_release();  // the new zero is checked like the first one
  return true;
}

bool Controller::check(const Input& input, double& dt) const noexcept {
  const bool dt_ok = std::isfinite(input.dt) && input.dt > 0.0 && input.dt <= safety_.max_dt;
  // A measured position far outside the box is no robot's that followed a command inside it: taken,
  // it would start the command there, or a tracking hold would restart the command at the box's
  // nearest point, a step of that size for the arm in one cycle.
  const bool pose_ok = all_finite(input.pose_measured) &&
                       std::abs(input.pose_measured.orientation.norm() - 1.0) < 0.1 &&
                       distance_outside_workspace(config_->safety, input.pose_measured.position) <=
                           config_->safety.measured_position_margin;
  const bool age_ok = std::isfinite(input.sample_age) && input.sample_age >= 0.0;
  if (dt_ok && pose_ok && age_ok && all_finite(input.wrench_sensor)) {
    dt = input.dt;
    return true;
  }
  // A hold still needs a step to decelerate over: the time that really elapsed when dt itself is usable
  // (capped at max_dt, like any stalled step), so the braking stays within max_acceleration for any
  // spacing of cycles; the nominal period only when dt is not a time at all.
  dt = std::isfinite(input.dt) && input.dt > 0.0 ? std::min(input.dt, safety_.max_dt) : config_->period;
  return false;
}

Status Controller::update(const Input& input, Output& output) noexcept {
  ++counters_.cycles;
  // 0. Live parameters staged since the previous cycle.
  take_live();
  // 1. Check the input; the first valid one initialises X_c at the measured pose.
  double dt = config_->period;
  const bool valid = check(input, dt);
  lower_acceleration_limit();
  lower_speed_limit(dt);
  if (!valid) ++counters_.invalid_inputs;
  if (!initialised_) {
    if (!valid) {
      fill_output(output, Status::InvalidInput);
      return Status::InvalidInput;
    }
    initialise(input.pose_measured);
  }
  // 2. Wrench preprocessing.
  Wrench w_op{};
  const Findings findings = preprocess(input, valid, dt, w_op);
  // 3. Supervise: the safety latch. Any status but Ok holds the robot and ignores the force.
  Status status = supervise(input, valid, dt, findings);
  const bool ok = status == Status::Ok;
  if (!ok) w_op = Wrench{};
  // 4. Decide (Algorithm 1, Sec. 6): mode and X_t.
  const Mode mode = decide(ok, dt, w_op.force);
  // 5-6. Motion generator (Eq. 3-5), blended (Eq. 7) on every mode switch.
  generate_motion(mode, dt);
  // 7. Admittance (Eq. 6) with the law's M and D and the autonomy the passivity guard admits; a hold
  //    decelerates to rest within the limits instead.
  const Request request = ok ? admittance(dt, w_op) : hold_request(dt);
  operator_wrench_base_ = w_op;
  // 8. Safety envelope, then integration of the limited state; the passivity guard books the step taken.
  const Vec3 velocity_before = state_.velocity;
  if (!envelope(request, dt, ok)) {
    status = Status::NonFiniteRecovered;
  } else if (ok) {
    book(dt, velocity_before, w_op.force, request.autonomy_force);
  }
  learn_targets(dt, input.pose_measured, valid, findings.force, valid && status == Status::Ok);
  fill_output(output, status);
  return status;
}

Findings Controller::preprocess(const Input& input, bool valid, double dt, Wrench& w_op) noexcept {
  Findings findings;
  findings.invalid_input = !valid;
  findings.stale = valid && input.sample_age > safety_.stale_timeout;
  // Fresh valid samples only: a stale one would be filtered in again.
  if (valid && !findings.stale) {
    // A slightly non-unit quaternion would scale the rotated force (and weaken the overload check).
    w_op = wrench_.update(dt, input.wrench_sensor, input.pose_measured.orientation.normalized());
    findings.taring = wrench_.taring();
    findings.force = wrench_.force_filtered_base().norm();
    findings.tracking_error = measure_tracking_error(dt, input.pose_measured);
  }
  return findings;
}

double Controller::measure_tracking_error(double dt, const Pose& measured) noexcept {
  // The robot is commanded X_c; one that does not follow (a joint limit, a collision, a dead driver)
  // must not diverge from the command unseen, while one whose driver lags is where X_c was.
  tracking_error_ = trail_.update(dt, measured.position, state_.position);
  return tracking_error_;
}

Status Controller::supervise(const Input& input, bool valid, double dt, const Findings& findings) noexcept {
  Latch tripped = Latch::None;
  bool released = false;
  const Status status = latch_.supervise(dt, findings, tripped, released);
  if (tripped == Latch::StaleSensor) ++counters_.stale_events;
  if (tripped == Latch::ProtectiveStop) ++counters_.protective_stops;
  if (tripped == Latch::TrackingError) ++counters_.tracking_holds;
  if (latch_.latch() == Latch::TrackingError && valid) resync_to_robot(input.pose_measured, findings.tracking_error);
  if (released) decision_.clear(state_.position);
  return status;
}

void Controller::resync_to_robot(const Pose& measured, double tracking_error) noexcept {
  // The command follows the measured pose (inside the workspace box) while the hold decelerates, or when
  // the robot is again beyond the limit, instead of pulling the arm toward where it could not go. At rest
  // the command stays: following the measurement every cycle would let an inner loop's sag drift the arm
  // without end, and a tool that turns with it shifts the sensor's gravity load until the release
  // threshold is never met.
  constexpr double kRestSpeed = 1e-9;  // [m/s], [rad/s]: the hold's deceleration ends at zero
  const bool hold_moving = state_.velocity.norm() > kRestSpeed || state_.angular_velocity.norm() > kRestSpeed;
  if (!hold_moving && tracking_error <= safety_.tracking_error_limit) return;
  // Inside the box, and back from each wall the velocity heads for by its stopping distance v^2 / (2 a)
  // (a: the per-axis braking budget of limit_translation), so the hold still brakes within
  // max_acceleration: restarted on a robot stuck at a wall, the command would have to stop at once.
  const SafetyConfig& s = safety_;
  const double a_axis = s.max_acceleration / std::sqrt(3.0);
  Vec3 lo = s.workspace_min, hi = s.workspace_max;
  for (int i = 0; i < 3; ++i) {
    const double v = state_.velocity[i], d_stop = v * v / (2.0 * a_axis);
    if (v > 0.0) hi[i] = std::max(s.workspace_min[i], hi[i] - d_stop);
    if (v < 0.0) lo[i] = std::min(s.workspace_max[i], lo[i] + d_stop);
  }
  state_.position = measured.position.cwiseMax(lo).cwiseMin(hi);
  state_.orientation = measured.orientation.normalized();
  motion_.reset(state_.position);
}

Mode Controller::decide(bool ok, double dt, const Vec3& force_base) noexcept {
  const Vec3& x_c = state_.position;
  // A rich model's history sees every cycle's force, zero while holding; its velocity is the command
  // (the previous cycle's x_c'), never the measured motion, which lags it on a real arm.
  RichCycle rich{};
  if (intention_.layout() == InputLayout::Rich) {
    advance_force_history(dt, force_base, force_history_);
    rich = RichCycle{force_history_.force_rate, state_.velocity, force_history_.push_age};
  }
  if (!ok) {
    decision_.hold(x_c);
    return decision_.mode();
  }
  // The motion the operator's force alone induces through the admittance (its free-motion speed), with
  // the damping the law has been applying (the nominal one for the constant law).
  const Vec3 operator_velocity =
      clamp_norm(force_base.cwiseQuotient(variable_.damping().cwiseMax(1e-6)), safety_.max_velocity);
  decision_.update(DecisionInput{dt, x_c, force_base, operator_velocity, guard_.tank().depleted(), rich}, intention_);
  note_decision_events();
  return decision_.mode();
}

void Controller::generate_motion(Mode mode, double dt) noexcept {
  // Eq. 3-5; passive and hold: Xd'' = Xd' = 0, X_d = X_c.
  const Vec3& x_c = state_.position;
  if (mode == Mode::Passive || mode == Mode::Hold) {
    motion_.make_passive(x_c);
  } else {
    motion_.step(dt, decision_.x_target(), x_c);
  }
  const DesiredMotion& raw = motion_.desired();
  // Eq. 7 on every mode switch.
  if (mode != mode_) blender_.start(desired_command_.velocity, raw.velocity);
  desired_command_ = raw;
  if (mode != Mode::Hold) blender_.apply(dt, desired_command_.velocity, desired_command_.acceleration);
  mode_ = mode;
}

Controller::Request Controller::admittance(double dt, const Wrench& w_op) noexcept {
  if (admittance_ramp_) step_admittance_toward(dt, w_op.force);
  // The law's damping and mass for this cycle, from the force and the motion so far.
  variable_.update(dt, w_op.force, state_.velocity, state_.acceleration);
  const double mass_work = guard_.admit_mass(variable_, state_.velocity);
  const Vec3& m = variable_.mass();
  const Vec3& k = config_->admittance.stiffness;
  const Vec3 request =
      admittance_acceleration(m, variable_.damping(), k, state_, desired_command_, w_op.force);
  // What X_d adds to Eq. 6, X_d'' + (D X_d' - K (X_c - X_d)) / M: the autonomy's share, F_a / M.
  const Vec3 autonomy = desired_command_.acceleration +
                        (variable_.damping().cwiseProduct(desired_command_.velocity) -
                         k.cwiseProduct(state_.position - desired_command_.position))
                            .cwiseQuotient(m);
  const PassivityGuard::Admitted admitted =
      guard_.admit_autonomy(safety_, state_, m, mass_work, request, autonomy, w_op.force, dt);
  return Request{admitted.acceleration, rotational_acceleration(config_->admittance, state_, w_op.torque, dt),
                 admitted.autonomy_force};
}

Controller::Request Controller::hold_request(double dt) noexcept {
  // The force the law was following is gone: start again from the nominal admittance.
  variable_.reset();
  guard_.forget_mass(variable_.mass_nominal());
  return Request{-state_.velocity / dt, -state_.angular_velocity / dt, Vec3::Zero()};
}

void Controller::book(double dt, const Vec3& velocity_before, const Vec3& force_base,
                      const Vec3& autonomy_force) noexcept {
  guard_.book(dt, velocity_before, state_, variable_.mass(), force_base, autonomy_force);
  counters_.tank_depletions = guard_.tank().depletions();
}

void Controller::note_decision_events() noexcept {
  static_cast<DecisionCounters&>(counters_) = decision_.counters();
}

bool Controller::envelope(const Request& request, double dt, bool ok) noexcept {
  const Vec3& alpha_request = request.alpha;
  const CompliantState previous = state_;
  const LimitedStep step = limit_translation(safety_, state_.position, state_.velocity,
                                             request.acceleration, dt);
  state_.velocity = step.velocity;
  state_.acceleration = step.acceleration;
  // A lowered speed limit the budget could not reach this cycle (wall braking took it) is the speed:
  // the limit in force follows the speed down as fast as the acceleration limit allows.
  safety_.max_velocity = std::max(safety_.max_velocity, std::min(step.velocity.norm(), config_->safety.max_velocity));
  // The braking keeps the box; this guard only stops rounding from carrying the robot further out
  // than it already is (a robot started outside the box may move only inward, without a jump).
  const Vec3 position_next = state_.position + step.velocity * dt;
  state_.position = position_next.cwiseMax(safety_.workspace_min.cwiseMin(state_.position))
                        .cwiseMin(safety_.workspace_max.cwiseMax(state_.position));
  const Vec3 alpha = clamp_norm(alpha_request, safety_.max_angular_acceleration);
  const Vec3 omega = clamp_norm(state_.angular_velocity + alpha * dt, safety_.max_angular_velocity);
  const bool rot_saturated = (omega - (state_.angular_velocity + alpha_request * dt)).squaredNorm() > 1e-24;
  state_.angular_velocity = omega;
  state_.orientation = integrate_orientation(state_.orientation, omega, dt);
  saturated_ = step.saturated || (ok && rot_saturated);
  if (saturated_ && ok) ++counters_.saturated_cycles;

  // Last line of defence: nothing non-finite ever leaves the controller.
  if (!(state_.position.allFinite() && state_.velocity.allFinite() && state_.acceleration.allFinite() &&
        all_finite(state_.orientation) && state_.angular_velocity.allFinite())) {
    // Back to the last good state, then one hold step from it: decelerating within the limits keeps
    // the command continuous (zeroing the velocity would be an unbounded acceleration).
    state_ = previous;
    const LimitedStep hold = limit_translation(safety_, state_.position, state_.velocity,
                                               -state_.velocity / dt, dt);
    state_.velocity = hold.velocity;
    state_.acceleration = hold.acceleration;
    state_.position += hold.velocity * dt;
    state_.angular_velocity =
        state_.angular_velocity -
        clamp_norm(state_.angular_velocity / dt, safety_.max_angular_acceleration) * dt;
    state_.orientation = integrate_orientation(state_.orientation, state_.angular_velocity, dt);
    motion_.make_passive(state_.position);
    desired_command_ = motion_.desired();
    blender_.reset();
    ++counters_.nonfinite_recoveries;
    return false;
  }
  return true;
}

void Controller::fill_output(Output& out, Status status) const noexcept {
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
  out.tank_level = guard_.tank().level();
  out.tank_depleted = guard_.tank().depleted();
  out.port_energy = guard_.port_energy();
  out.saturated = saturated_;
  out.candidates = decision_.candidates().states();
  out.num_classes = intention_.num_classes();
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
