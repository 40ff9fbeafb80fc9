#include "sim/operator.hpp"

#include "sharc/filters.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace sharc::sim {

namespace {

// Acting out a class: how long rests and pushes last relative to the user's rest_time and push_time.
// From the lab's recordings (first half of each class block, docs/LEARNING.md): an operator opposing
// the robot keeps pushing with short breaks (a rest lets the robot go on), one deviating rests long
// while the robot returns toward its path. Indexed by Intention.
constexpr std::array<double, kNumIntentions> kRestFactor{1.0, 0.3, 1.0, 1.6};
constexpr std::array<double, kNumIntentions> kPushFactor{1.0, 1.3, 1.0, 0.8};

// The central 98 % of a log-normal stroke lies within exp(mu -+ kStrokeZ sigma).
constexpr double kStrokeZ = 2.326;

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

}  // namespace

std::string_view to_string(Intention i) noexcept {
  switch (i) {
    case Intention::Accompany: return "accompany";
    case Intention::Opposite: return "opposite";
    case Intention::Coinciding: return "coinciding";
    case Intention::CoincidingDeviation: return "coinciding_deviation";
  }
  return "unknown";
}

double minimum_jerk(double tau) noexcept {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

double minimum_jerk_rate(double tau) noexcept {
  if (tau <= 0.0 || tau >= 1.0) return 0.0;
  return 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
}

double lognormal_progress(double t, double mu, double sigma) noexcept {
  if (t <= 0.0) return 0.0;
  return normal_cdf((std::log(t) - mu) / sigma);
}

double lognormal_rate(double t, double mu, double sigma) noexcept {
  if (t <= 0.0) return 0.0;
  const double z = (std::log(t) - mu) / sigma;
  return std::exp(-0.5 * z * z) / (sigma * std::sqrt(2.0 * std::numbers::pi) * t);
}

double lognormal_rate_derivative(double t, double mu, double sigma) noexcept {
  if (t <= 0.0) return 0.0;
  const double z = (std::log(t) - mu) / sigma;
  return -lognormal_rate(t, mu, sigma) * (1.0 + z / sigma) / t;
}

UserParams UserPopulation::default_spread() {
  UserParams s;
  s.hand_stiffness = 0.25;
  s.hand_damping = 0.3;
  s.relaxed_stiffness = 0.4;
  s.relaxed_damping = 0.4;
  s.follow_time = 0.3;
  s.hand_weight = 0.5;
  s.force_noise = 0.4;
  s.tremor_amplitude = 0.4;
  s.tremor_frequency = 0.12;
  s.max_force = 0.15;
  s.reaction_time = 0.2;
  s.rise_time = 0.3;
  s.release_time = 0.3;
  s.push_force = 0.3;
  s.oppose_force = 0.3;
  s.touch_force = 0.4;
  s.push_time = 0.3;
  s.rest_time = 0.4;
  s.force_wander = 0.3;
  s.aim_error = 0.4;
  s.aim_wander = 0.4;
  s.deviation_angle = 0.12;
  s.deviation_distance = 0.35;
  s.reach_speed = 0.25;
  s.stroke_duration = 0.2;
  s.stroke_log_spread = 0.2;
  s.stroke_gain = 0.2;
  s.path_curvature = 0.3;
  s.aim_decay = 0.1;
  s.lift_height = 0.4;
  s.carry_time = 0.3;
  s.amplitude_error = 0.3;
  s.replan_interval = 0.2;
  s.hesitation_rate = 0.4;
  s.reaim_rate = 0.4;
  s.load_model_error = 0.3;
  s.adaptation_time = 0.3;
  s.deviate_force = 0.3;
  s.opposite_aim_factor = 0.3;
  s.force_noise_ratio = 0.3;
  s.speed_amplitude_exponent = 0.15;
  s.let_go_rate = 0.5;
  s.let_go_time = 0.4;
  s.let_go_rest_share = 0.3;
  s.carried_speed = 0.3;
  return s;
}

UserParams UserPopulation::no_spread() {
  UserParams s;
  UserParams::visit_parameters(s, [](const ParameterInfo&, double& v) { v = 0.0; });
  return s;
}

UserParams UserPopulation::draw(std::uint64_t seed, std::uint64_t user_id) const {
  Rng rng(derive_seed(seed, user_id));
  const auto ln = [&rng](double centre, double sigma, double lo, double hi) {
    return std::clamp(centre * std::exp(sigma * rng.normal()), lo, hi);
  };
  const UserParams& m = median;
  const UserParams& s = spread;
  UserParams u;
  // Ranges: the plausible span of each quantity for an adult's arm in hand guiding (reference.md Sec. 5:
  // hand-guiding forces 5-30 N with peaks near 50 N, speeds 0.1-0.5 m/s). The draw order is fixed: a
  // new parameter is drawn after the existing ones, so adding one does not change the others' users.
  u.hand_stiffness = ln(m.hand_stiffness, s.hand_stiffness, 100.0, 1500.0);
  u.hand_damping = ln(m.hand_damping, s.hand_damping, 2.0, 100.0);
  u.reach_speed = ln(m.reach_speed, s.reach_speed, 0.04, 0.5);
  u.push_force = ln(m.push_force, s.push_force, 2.0, 60.0);
  u.oppose_force = ln(m.oppose_force, s.oppose_force, 4.0, 90.0);
  u.touch_force = ln(m.touch_force, s.touch_force, 0.1, 4.0);
  u.force_noise = ln(m.force_noise, s.force_noise, 0.0, 5.0);
  u.tremor_amplitude = ln(m.tremor_amplitude, s.tremor_amplitude, 0.0, 2.0);
  u.tremor_frequency = ln(m.tremor_frequency, s.tremor_frequency, 6.0, 13.0);
  u.reaction_time = ln(m.reaction_time, s.reaction_time, 0.08, 0.5);
  u.rise_time = ln(m.rise_time, s.rise_time, 0.03, 0.8);
  u.aim_error = ln(m.aim_error, s.aim_error, 0.0, 0.6);
  u.deviation_angle = ln(m.deviation_angle, s.deviation_angle, 0.6, 2.4);
  u.deviation_distance = ln(m.deviation_distance, s.deviation_distance, 0.02, 0.25);
  u.max_force = ln(m.max_force, s.max_force, 30.0, 130.0);
  u.relaxed_stiffness = ln(m.relaxed_stiffness, s.relaxed_stiffness, 5.0, 400.0);
  u.relaxed_damping = ln(m.relaxed_damping, s.relaxed_damping, 0.5, 40.0);
  u.follow_time = ln(m.follow_time, s.follow_time, 0.02, 1.0);
  u.hand_weight = ln(m.hand_weight, s.hand_weight, 0.0, 8.0);
  u.release_time = ln(m.release_time, s.release_time, 0.05, 1.0);
  u.push_time = ln(m.push_time, s.push_time, 0.2, 6.0);
  u.rest_time = ln(m.rest_time, s.rest_time, 0.05, 6.0);
  u.force_wander = ln(m.force_wander, s.force_wander, 0.0, 1.0);
  u.aim_wander = ln(m.aim_wander, s.aim_wander, 0.0, 0.5);
  u.stroke_log_spread = ln(m.stroke_log_spread, s.stroke_log_spread, 0.1, 0.8);
  u.path_curvature = ln(m.path_curvature, s.path_curvature, 0.0, 0.8);
  u.amplitude_error = ln(m.amplitude_error, s.amplitude_error, 0.0, 0.4);
  u.replan_interval = ln(m.replan_interval, s.replan_interval, 0.1, 1.0);
  u.hesitation_rate = ln(m.hesitation_rate, s.hesitation_rate, 0.0, 1.0);
  u.reaim_rate = ln(m.reaim_rate, s.reaim_rate, 0.0, 1.0);
  u.load_model_error = ln(m.load_model_error, s.load_model_error, 0.0, 0.5);
  u.adaptation_time = ln(m.adaptation_time, s.adaptation_time, 0.05, 3.0);
  u.deviate_force = ln(m.deviate_force, s.deviate_force, 2.0, 90.0);
  u.opposite_aim_factor = ln(m.opposite_aim_factor, s.opposite_aim_factor, 0.0, 2.0);
  u.force_noise_ratio = ln(m.force_noise_ratio, s.force_noise_ratio, 0.0, 0.3);
  u.stroke_duration = ln(m.stroke_duration, s.stroke_duration, 0.2, 3.0);
  u.stroke_gain = ln(m.stroke_gain, s.stroke_gain, 0.05, 1.0);
  u.aim_decay = ln(m.aim_decay, s.aim_decay, 0.0, 1.0);
  u.lift_height = ln(m.lift_height, s.lift_height, 0.0, 0.15);
  u.carry_time = ln(m.carry_time, s.carry_time, 0.05, 2.0);
  u.speed_amplitude_exponent = ln(m.speed_amplitude_exponent, s.speed_amplitude_exponent, 0.0, 1.0);
  u.let_go_rate = ln(m.let_go_rate, s.let_go_rate, 0.0, 5.0);
  u.let_go_time = ln(m.let_go_time, s.let_go_time, 0.1, 10.0);
  u.let_go_rest_share = ln(m.let_go_rest_share, s.let_go_rest_share, 0.0, 1.0);
  u.carried_speed = ln(m.carried_speed, s.carried_speed, 0.01, 0.2);
  return u;
}

Operator::Operator(const UserParams& params, std::uint64_t seed)
    : params_(params), rng_(seed), let_go_rng_(derive_seed(seed, 0x1e760)) {
  load_factor_ = std::exp(params_.load_model_error * rng_.normal());
}

void Operator::set_load(double damping, double mass, double max_speed, double response_delay) {
  load_damping_ = std::max(0.0, damping);
  load_mass_ = std::max(0.0, mass);
  load_max_speed_ = std::max(1e-3, max_speed);
  response_delay_ = std::isfinite(response_delay) ? std::max(0.0, response_delay) : 0.0;
}

void Operator::update_efference(double t, double dt) {
  // The learned admittance M v' + D v = F driven by the hand's last force (semi-implicit Euler), at
  // most the speed limit; what it commanded over the last response_delay the arm has yet to make.
  const double damping = load_damping_ * load_factor_;
  if (dt > 0.0) {
    v_model_ = load_mass_ > 0.0 ? Vec3((v_model_ + dt / load_mass_ * last_force_) / (1.0 + dt * damping / load_mass_))
                                : Vec3(damping > 0.0 ? Vec3(last_force_ / damping) : Vec3::Zero());
    efference_.push_back(Efference{t, dt, clamp_norm(v_model_, load_max_speed_)});
  }
  while (!efference_.empty() && efference_.front().t <= t - response_delay_) efference_.pop_front();
  pending_.setZero();
  for (const Efference& e : efference_) pending_ += e.velocity * e.dt;
  // The rate: commanded now, minus what the arm makes now (commanded one delay ago).
  pending_rate_ = efference_.empty() ? Vec3::Zero() : Vec3(efference_.back().velocity - efference_.front().velocity);
}

Vec3 Operator::random_unit() {
  Vec3 v;
  do {
    v = Vec3(rng_.normal(), rng_.normal(), rng_.normal());
  } while (v.squaredNorm() < 1e-12);
  return v.normalized();
}

Vec3 Operator::perturb_direction(const Vec3& d, double std_rad) {
  // Rotation by a normal angle about a random axis perpendicular to d.
  Vec3 axis = d.cross(random_unit());
  if (axis.squaredNorm() < 1e-12) return d;
  axis.normalize();
  return Eigen::AngleAxisd(std_rad * rng_.normal(), axis) * d;
}

void Operator::begin_contact(double t, const Vec3& x_seen) {
  phase_ = Phase::Acting;
  t_contact_ = t;
  x_follow_ = x_seen;
  v_follow_.setZero();
  activation_ = 0.0;
  fluctuation_.setZero();
  tremor_axis_ = random_unit();
  tremor_phase_ = rng_.uniform(0.0, 2.0 * std::numbers::pi);
}

// ---- act(): pushes and rests --------------------------------------------------------------------------

void Operator::act(Intention intention, const Segment& path, double t) {
  const bool continuing = phase_ == Phase::Acting && mode_ == Mode::Intent;
  mode_ = Mode::Intent;
  intention_ = intention;
  path_ = path;
  path_direction_ = path.length() > 1e-9 ? Vec3((path.end - path.start).normalized()) : Vec3::UnitX();
  t_cue_ = t;
  holding_ = false;
  const Vec3& d = path_direction_;
  const double vary = std::exp(0.15 * rng_.normal());  // episode-to-episode variation of one user
  switch (intention) {
    case Intention::Accompany:
      push_direction_ = random_unit();
      push_magnitude_ = params_.touch_force * std::exp(0.3 * rng_.normal());
      break;
    case Intention::Coinciding:
      push_direction_ = perturb_direction(d, params_.aim_error);
      push_magnitude_ = params_.push_force * vary;
      break;
    case Intention::Opposite:
      push_direction_ = perturb_direction(-d, params_.aim_error * params_.opposite_aim_factor);
      push_magnitude_ = params_.oppose_force * vary;
      break;
    case Intention::CoincidingDeviation: {
      lateral_ = d.cross(random_unit());
      if (lateral_.squaredNorm() < 1e-12) lateral_ = d.unitOrthogonal();
      lateral_.normalize();
      deviation_distance_ = params_.deviation_distance * std::exp(0.2 * rng_.normal());
      // The push first leaves the path at beta0 from its direction: it aims at a point
      // deviation_distance off the path and deviation_lead ahead of the closest point.
      const double beta0 = std::clamp(params_.deviation_angle + 0.25 * rng_.normal(), 0.5, 2.5);
      deviation_lead_ = deviation_distance_ / std::tan(beta0);
      push_direction_ = std::cos(beta0) * d + std::sin(beta0) * lateral_;
      push_magnitude_ = params_.deviate_force * vary;
      break;
    }
  }
  if (continuing) {
    schedule_rest(t);  // a new segment: the hand stays on and rests first
  } else {
    phase_ = Phase::Reacting;
    t_contact_ = t + params_.reaction_time;
  }
}

void Operator::schedule_rest(double t) {
  const double factor = kRestFactor[static_cast<std::size_t>(intention_)];
  activation_at_bout_start_ = activation_;
  pushing_ = false;
  bout_start_ = t;
  bout_fall_ = params_.release_time * std::exp(0.2 * rng_.normal());
  bout_end_ = t + std::max(bout_fall_, params_.rest_time * factor * std::exp(0.5 * rng_.normal()));
}

void Operator::schedule_push(double t) {
  const double factor = kPushFactor[static_cast<std::size_t>(intention_)];
  activation_at_bout_start_ = activation_;
  pushing_ = true;
  bout_start_ = t;
  bout_rise_ = params_.rise_time * std::exp(0.2 * rng_.normal());
  bout_fall_ = params_.release_time * std::exp(0.2 * rng_.normal());
  bout_end_ = t + std::max(bout_rise_ + bout_fall_, params_.push_time * factor * std::exp(0.4 * rng_.normal()));
}

double Operator::push_activation(double t) const {
  const double a0 = activation_at_bout_start_;
  if (!pushing_) return a0 * (1.0 - minimum_jerk((t - bout_start_) / std::max(bout_fall_, 1e-3)));
  const double fall_start = bout_end_ - bout_fall_;
  const auto rising = [&](double tt) {
    return a0 + (1.0 - a0) * minimum_jerk((tt - bout_start_) / std::max(bout_rise_, 1e-3));
  };
  if (t < fall_start) return rising(t);
  return rising(fall_start) * (1.0 - minimum_jerk((t - fall_start) / std::max(bout_fall_, 1e-3)));
}

Vec3 Operator::intent_direction(const Vec3& x_seen) {
  Vec3 dir = push_direction_;
  if (intention_ == Intention::CoincidingDeviation) {
    // Toward the point off the path: the push turns toward the path's direction as the robot moves out.
    const ClosestPoint cp = closest_point(path_, x_seen);
    const Vec3 aim = cp.point + deviation_distance_ * lateral_ + deviation_lead_ * path_direction_;
    const Vec3 to_aim = aim - x_seen;
    if (!holding_ && cp.distance >= 0.9 * deviation_distance_) holding_ = true;
    dir = to_aim.norm() > 1e-3 ? Vec3(to_aim.normalized()) : path_direction_;
  }
  // Slow wander of the direction (perpendicular part only).
  const Vec3 w = wander_ - wander_.dot(dir) * dir;
  return (dir + w).normalized();
}

// ---- reach(): strokes and intermittent re-planning ----------------------------------------------------

Operator::Stroke Operator::make_stroke(double t_start, const Vec3& displacement) {
  Stroke s;
  s.amplitude = displacement;
  s.sigma = std::clamp(params_.stroke_log_spread * std::exp(0.15 * rng_.normal()), 0.1, 0.8);
  const double duration = params_.stroke_duration * std::exp(0.15 * rng_.normal());
  s.mu = std::log(duration / (2.0 * std::sinh(kStrokeZ * s.sigma)));
  s.t0 = t_start - std::exp(s.mu - kStrokeZ * s.sigma);  // 1 % of the stroke done at t_start
  return s;
}

void Operator::start_reach(double t, const Vec3& from) {
  n_strokes_ = 0;
  strokes_total_ = 0;
  anchor_ = from;
  anchor_shift_.setZero();
  shift_start_ = t;
  pause_until_ = -1.0;
  pause_at_ = -1.0;
  const double length = (goal_ - from).norm();
  // Reaches curve consistently by a few degrees (the curvature's size varies little, its side with
  // the direction of the move: Flash & Hogan 1985, Wolpert et al. 1994).
  aim_bias_ = (rng_.uniform() < 0.5 ? -1.0 : 1.0) * params_.path_curvature * std::exp(0.3 * rng_.normal());
  if (rng_.uniform() < params_.reaim_rate) {
    // A wrong first aim (toward another place), corrected as the re-plans see it.
    aim_bias_ = (rng_.uniform() < 0.5 ? -1.0 : 1.0) * rng_.uniform(0.3, 0.6);
  }
  if (rng_.uniform() < params_.hesitation_rate) pause_at_ = length * rng_.uniform(0.35, 0.65);
  // Longer moves are faster: peak speed grows with amplitude to a power below one, duration slowly
  // (Gordon, Ghilardi & Ghez 1994). The real passive session's moves give an exponent of 0.67 on their
  // first half, 0.70 on the second (docs/SIMULATION.md).
  reach_span_ = (goal_ - from).head<2>().norm();
  cruise_speed_ = params_.reach_speed *
                  std::pow(std::max(length, 0.02) / kReachReferenceLength, params_.speed_amplitude_exponent);
  t_give_up_ = t + length / std::max(cruise_speed_, 1e-3) + 2.0 * params_.stroke_duration + give_up_;
  next_replan_ = t;
}

void Operator::plan_state(double t, Vec3& position, Vec3& velocity, Vec3& acceleration) const {
  // The anchor's shift at a re-plan is blended in over kShiftBlend, so the reference does not jump.
  // Its rate is no motion the operator means (it only moves the reference to where the handle is), so
  // it is left out of the planned velocity the load model and the arm's damping act on.
  position = anchor_ - (1.0 - minimum_jerk((t - shift_start_) / kShiftBlend)) * anchor_shift_;
  velocity.setZero();
  acceleration.setZero();
  const double tc = std::max(params_.carry_time, 1e-3), fade = std::exp(-std::max(0.0, t - carry_start_) / tc);
  position += carry_ * (tc * (1.0 - fade));
  velocity += carry_ * fade;
  acceleration -= carry_ * (fade / tc);
  for (std::size_t i = 0; i < n_strokes_; ++i) {
    const Stroke& s = strokes_[i];
    const double p = lognormal_progress(t - s.t0, s.mu, s.sigma);
    const double r = lognormal_rate(t - s.t0, s.mu, s.sigma);
    const double dr = lognormal_rate_derivative(t - s.t0, s.mu, s.sigma);
    position += s.amplitude * p;
    velocity += s.amplitude * r;
    acceleration += s.amplitude * dr;
  }
}

Vec3 Operator::plan_remaining(double t) const {
  const double tc = std::max(params_.carry_time, 1e-3);
  Vec3 left = carry_ * (tc * std::exp(-std::max(0.0, t - carry_start_) / tc));
  for (std::size_t i = 0; i < n_strokes_; ++i) {
    const Stroke& s = strokes_[i];
    left += s.amplitude * (1.0 - lognormal_progress(t - s.t0, s.mu, s.sigma));
  }
  return left;
}

void Operator::replan(double t, const Vec3& x_seen, const Vec3& v_seen) {
  v_seen_at_replan_ = v_seen;
  // Fold finished sub-movements into the anchor.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n_strokes_; ++i) {
    const Stroke& s = strokes_[i];
    if (lognormal_progress(t - s.t0, s.mu, s.sigma) > 0.9999) {
      anchor_ += s.amplitude;
    } else {
      strokes_[kept++] = s;
    }
  }
  n_strokes_ = kept;
  // The extra speed taken in at the last re-plan: what it has moved so far stays in the plan, the rest
  // is replaced by what is seen now.
  const double tc = std::max(params_.carry_time, 1e-3);
  anchor_ += carry_ * (tc * (1.0 - std::exp(-std::max(0.0, t - carry_start_) / tc)));
  Vec3 v_strokes = Vec3::Zero();
  for (std::size_t i = 0; i < n_strokes_; ++i)
    v_strokes += strokes_[i].amplitude * lognormal_rate(t - strokes_[i].t0, strokes_[i].mu, strokes_[i].sigma);
  carry_.setZero();
  carry_start_ = t;
  // The handle is where it is: the rest of the plan starts from there (blended in from the anchor as
  // it is now, which may itself still be blending in the previous shift).
  Vec3 x_now, v_now, a_now;
  plan_state(t, x_now, v_now, a_now);
  const Vec3 shift = x_seen - x_now;
  const Vec3 anchor_now = anchor_ - (1.0 - minimum_jerk((t - shift_start_) / kShiftBlend)) * anchor_shift_;
  anchor_ = anchor_now + shift;
  anchor_shift_ = shift;
  shift_start_ = t;
  // Carried toward the goal faster than planned by the robot's own motion (not by the operator's push:
  // at most what it has felt the robot do by itself): the plan goes with it (minimal intervention),
  // the extra speed along the goal direction fading over carry_time.
  const Vec3 to_goal = goal_ - x_seen;
  if (to_goal.norm() > tolerance_) {
    const Vec3 g = to_goal.normalized();
    const double extra = std::min((v_seen_at_replan_ - v_strokes).dot(g), v_auto_.dot(g));
    if (extra > 0.0) carry_ = std::min(extra, to_goal.norm() / tc) * g;
  }
  // One sub-movement toward the goal: a share of the distance not yet planned, no more than the
  // preferred speed allows over one re-planning interval, aimed with the bias left.
  // Carrying something from place to place over a table, the hand lifts it on the way: the aim point
  // is raised by lift_height while most of the move is still ahead, and comes down to the goal. "Ahead"
  // is measured across the table only: counted in 3-D, a hand held high would read more of the move
  // ahead, raise its own aim and never come down (it stalled above short moves' goals).
  const double ahead = reach_span_ > 0.02 ? (goal_ - x_seen).head<2>().norm() / reach_span_ : 0.0;
  const Vec3 aim_point = goal_ + params_.lift_height * std::clamp((ahead - 0.3) / 0.4, 0.0, 1.0) * Vec3::UnitZ();
  const Vec3 unplanned = aim_point - (x_seen + plan_remaining(t));
  const double distance = unplanned.norm();
  if (pause_at_ >= 0.0 && (goal_ - x_seen).norm() <= pause_at_) {
    pause_until_ = t + rng_.uniform(0.3, 0.7);  // hesitates, then goes on
    pause_at_ = -1.0;
  }
  if (t < pause_until_ || distance < 0.25 * tolerance_ || n_strokes_ >= kMaxStrokes) return;
  const double speed = std::min(cruise_speed_, 0.8 * load_max_speed_);
  const double step = std::min(params_.stroke_gain * distance, speed * params_.replan_interval) *
                      std::max(0.2, 1.0 + params_.amplitude_error * rng_.normal());
  const Vec3 aim = Eigen::AngleAxisd(aim_bias_, Vec3::UnitZ()) * (unplanned / distance);
  aim_bias_ = params_.aim_decay * aim_bias_ + 0.02 * rng_.normal();
  strokes_[n_strokes_++] = make_stroke(t, std::min(step, distance) * aim);
  ++strokes_total_;
}

void Operator::reach(const Vec3& goal, double dwell, double t, double tolerance, double give_up) {
  mode_ = Mode::Reach;
  goal_ = goal;
  dwell_ = std::max(0.0, dwell);
  tolerance_ = tolerance;
  give_up_ = give_up;
  t_cue_ = t;
  t_contact_ = t + params_.reaction_time;
  phase_ = Phase::Reacting;
  n_strokes_ = 0;
  v_auto_.setZero();
  carry_.setZero();
  let_go_ = false;
}

void Operator::release() {
  phase_ = Phase::Idle;
  mode_ = Mode::None;
  activation_ = 0.0;
  pushing_ = false;
  let_go_ = false;
  last_force_.setZero();
}

// ---- the hand ------------------------------------------------------------------------------------------

void Operator::perceive(double t, Vec3& position, Vec3& velocity) const {
  // The handle's motion as felt one proprioceptive delay ago, extrapolated over that delay with the
  // velocity and acceleration felt then (acceleration from the velocity over kAccelerationWindow).
  std::size_t i = history_.size() - 1;
  while (i > 0 && history_[i].t > t - kProprioceptiveDelay) --i;
  const Sample& felt = history_[i];
  std::size_t j = i;
  while (j > 0 && history_[j].t > felt.t - kAccelerationWindow) --j;
  const double window = felt.t - history_[j].t;
  const Vec3 a = window > 1e-9 ? Vec3((felt.velocity - history_[j].velocity) / window) : Vec3::Zero();
  const double delay = std::max(0.0, t - felt.t);
  position = felt.position + felt.velocity * delay + 0.5 * a * delay * delay;
  velocity = felt.velocity + a * delay;
}

Vec3 Operator::sense(double t, const RobotState& robot, Vec3& velocity_seen) {
  history_.push_back(Sample{t, robot.position, robot.velocity});
  // Keep what perceive() needs: one proprioceptive delay plus the acceleration window.
  while (history_.size() >= 2 && history_[1].t <= t - kProprioceptiveDelay - kAccelerationWindow) history_.pop_front();
  Vec3 x_seen;
  perceive(t, x_seen, velocity_seen);
  return x_seen;
}

void Operator::advance_phase(double t, const Vec3& x_seen) {
  if (phase_ == Phase::Reacting && t + 1e-12 >= t_contact_) {
    begin_contact(t, x_seen);
    if (mode_ == Mode::Intent) {
      // Touching first, then the first push soon after the grip has closed.
      pushing_ = false;
      activation_at_bout_start_ = 0.0;
      bout_start_ = t;
      bout_fall_ = params_.release_time;
      bout_end_ = t + params_.rise_time * rng_.uniform(0.3, 1.5);
    } else if (mode_ == Mode::Reach) {
      start_reach(t, x_seen);
    }
  }
  if (phase_ == Phase::Dwelling && t >= t_release_ + dwell_) phase_ = Phase::Done;
}

void Operator::advance_disturbances(double dt, const Vec3& x_seen) {
  // Slow fluctuations: the force noise (Ornstein-Uhlenbeck, 0.3 s correlation) and, for a push, the
  // wander of its magnitude and direction (0.5 s).
  constexpr double kCorrelation = 0.3;
  constexpr double kWanderCorrelation = 0.5;
  if (!(dt > 0.0)) return;
  const double a = std::min(1.0, dt / kCorrelation);
  const double b = std::sqrt(2.0 * a);
  for (int i = 0; i < 3; ++i) fluctuation_[i] += -a * fluctuation_[i] + b * rng_.normal();
  const double aw = std::min(1.0, dt / kWanderCorrelation);
  const double bw = std::sqrt(2.0 * aw);
  for (int i = 0; i < 3; ++i) wander_[i] += -aw * wander_[i] + params_.aim_wander * bw * rng_.normal();
  magnitude_wander_ += -aw * magnitude_wander_ + bw * rng_.normal();
  // The relaxed arm's posture follows the carried hand with a first-order lag.
  const double af = std::min(1.0, dt / std::max(params_.follow_time, 1e-3));
  const Vec3 x_prev = x_follow_;
  x_follow_ += af * (x_seen - x_follow_);
  v_follow_ = (x_follow_ - x_prev) / dt;
}

Vec3 Operator::intent_force(double t, const Vec3& x_seen, const Vec3& v_seen, const RobotState& robot,
                            double tremor) {
  double s = 1.0;
  Vec3 intent = push_magnitude_ * push_direction_;
  if (intention_ != Intention::Accompany) {
    if (t >= bout_end_) {
      if (pushing_) schedule_rest(t);
      else schedule_push(t);
    }
    s = push_activation(t);
    const double magnitude =
        push_magnitude_ * std::exp(params_.force_wander * magnitude_wander_ - 0.5 * params_.force_wander * params_.force_wander);
    intent = magnitude * intent_direction(x_seen);
  }
  activation_ = s;
  // Between the relaxed arm carried by the handle (s = 0) and the active arm tracking it (s = 1).
  const double k = params_.relaxed_stiffness + s * (params_.hand_stiffness - params_.relaxed_stiffness);
  const double d = params_.relaxed_damping + s * (params_.hand_damping - params_.relaxed_damping);
  const Vec3 x_ref = s * x_seen + (1.0 - s) * x_follow_;
  const Vec3 v_ref = s * v_seen + (1.0 - s) * v_follow_;
  Vec3 f = k * (x_ref - robot.position) + d * (v_ref - robot.velocity) + s * intent -
           (1.0 - s) * params_.hand_weight * Vec3::UnitZ();
  // Motor noise grows with the force meant (Harris & Wolpert 1998; Jones et al. 2002).
  const double noise = params_.force_noise + params_.force_noise_ratio * s * intent.norm();
  f += noise * fluctuation_ + (0.3 + 0.7 * s) * tremor * tremor_axis_;
  return f;
}

Vec3 Operator::reach_wanted_velocity(const Vec3& v_plan, const Vec3& x_seen) const {
  // What the operator's own push has to add to the robot's own motion. It does not brake a robot
  // that already heads for the goal faster than planned: voluntary control corrects what works
  // against the task, not what helps it (minimal intervention, Todorov & Jordan 2002); the arm's
  // intrinsic impedance resists any difference from the plan all the same, and that is felt.
  Vec3 wanted = v_plan - v_auto_;
  const Vec3 to_goal = goal_ - x_seen;
  if (to_goal.norm() > 1e-6) {
    const Vec3 g = to_goal.normalized();
    const double along = wanted.dot(g);
    if (along < 0.0 && v_auto_.dot(g) > 0.0) wanted -= along * g;
  }
  return wanted;
}

bool Operator::carried(const Vec3& x_seen) const {
  // The robot's own motion heads for the goal (within about 30 degrees of it) faster than carried_speed.
  constexpr double kCarriedCosine = 0.87;
  const Vec3 to_goal = goal_ - x_seen;
  if (to_goal.norm() <= tolerance_) return false;
  const double along = v_auto_.dot(to_goal.normalized());
  return along > params_.carried_speed && along > kCarriedCosine * v_auto_.norm();
}

void Operator::update_let_go(double t, double dt, const Vec3& x_seen) {
  const bool carried_now = carried(x_seen);
  if (let_go_) {
    if (t < let_go_until_ && carried_now) return;
    // The hand comes back: the grip closes again and the plan starts from where the handle is.
    let_go_ = false;
    t_contact_ = t;
    next_replan_ = t;
    return;
  }
  const bool gripping = t - t_contact_ >= params_.rise_time;
  if (!carried_now || !gripping || !(dt > 0.0) || params_.let_go_rate <= 0.0) return;
  if (let_go_rng_.uniform() >= -std::expm1(-params_.let_go_rate * dt)) return;
  let_go_ = true;
  let_go_resting_ = let_go_rng_.uniform() < params_.let_go_rest_share;
  let_go_until_ = t + params_.let_go_time * std::exp(0.5 * let_go_rng_.normal());
}

std::optional<Vec3> Operator::reach_force(double t, double dt, const Vec3& x_felt, const Vec3& v_felt,
                                          const RobotState& robot_felt, double tremor) {
  // Goal-directed: intermittent re-planning, the learned load model and the arm's impedance. Behind a
  // response delay all of it acts on the handle as predicted (set_load); the arrival is judged on the
  // handle as it is.
  Vec3 x_seen = x_felt, v_seen = v_felt;
  RobotState robot = robot_felt;
  if (response_delay_ > 0.0) {
    x_seen += pending_;
    v_seen += pending_rate_;
    robot.position += pending_;
    robot.velocity += pending_rate_;
  }
  if (t >= next_replan_) {
    replan(t, x_seen, v_seen);
    next_replan_ = t + params_.replan_interval * rng_.uniform(0.7, 1.3);
  }
  Vec3 v_plan, a_plan;
  plan_state(t, x_plan_, v_plan, a_plan);
  const double damping = load_damping_ * load_factor_;
  // The motion the robot makes by itself, as felt: what the handle does beyond what the operator's
  // own force explains through the learned load model.
  if (dt > 0.0 && damping > 0.0) {
    const double aa = std::min(1.0, dt / std::max(params_.adaptation_time, 1e-3));
    v_auto_ += aa * ((v_seen - last_force_ / damping) - v_auto_);
  }
  update_let_go(t, dt, x_seen);
  if (let_go_) {
    if (reach_arrived(t, robot_felt)) return std::nullopt;
    // Off the handle, or resting on it with the touch force.
    if (!let_go_resting_) return Vec3::Zero();
    return Vec3(-params_.touch_force * Vec3::UnitZ() + 0.3 * tremor * tremor_axis_);
  }
  // Pushing harder does not make the robot exceed its speed limit, and the operator knows that: the
  // load model asks for no more than the limit allows.
  const Vec3 wanted = reach_wanted_velocity(v_plan, x_seen);
  const Vec3 feedforward = damping * clamp_norm(wanted, load_max_speed_) + load_mass_ * a_plan;
  Vec3 f = feedforward + params_.hand_stiffness * (x_plan_ - robot.position) +
           params_.hand_damping * (v_plan - robot.velocity);
  f += (params_.force_noise + params_.force_noise_ratio * feedforward.norm()) * fluctuation_ + tremor * tremor_axis_;
  if (reach_arrived(t, robot_felt)) return std::nullopt;
  return f;
}

bool Operator::reach_arrived(double t, const RobotState& robot) {
  const bool slow = robot.velocity.norm() < 0.03;
  const bool arrived = (robot.position - goal_).norm() < tolerance_ && slow && plan_remaining(t).norm() < tolerance_;
  if (!arrived && t < t_give_up_) return false;
  phase_ = Phase::Dwelling;
  t_release_ = t;
  let_go_ = false;
  return true;
}

Wrench Operator::step(double t, const RobotState& robot) {
  const double dt = std::max(0.0, t - t_last_);
  t_last_ = t;
  Vec3 v_seen;
  const Vec3 x_seen = sense(t, robot, v_seen);
  if (response_delay_ > 0.0) update_efference(t, dt);
  advance_phase(t, x_seen);
  if (phase_ != Phase::Acting) {
    last_force_.setZero();
    return Wrench{};
  }
  advance_disturbances(dt, x_seen);
  const double grip = minimum_jerk((t - t_contact_) / std::max(params_.rise_time, 1e-3));
  const double tremor =
      params_.tremor_amplitude * std::sin(2.0 * std::numbers::pi * params_.tremor_frequency * t + tremor_phase_);
  Vec3 f;
  if (mode_ == Mode::Intent) {
    f = intent_force(t, x_seen, v_seen, robot, tremor);
  } else {
    const std::optional<Vec3> reach = reach_force(t, dt, x_seen, v_seen, robot, tremor);
    if (!reach) {
      last_force_.setZero();
      return Wrench{};
    }
    f = *reach;
  }
  last_force_ = clamp_norm(grip * f, params_.max_force);
  return Wrench{last_force_, Vec3::Zero()};
}

}  // namespace sharc::sim
