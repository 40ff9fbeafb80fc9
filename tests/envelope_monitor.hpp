#pragma once
// The safety envelope as a robot sees it, checked on what leaves Controller::update(): shared by the
// seeded property tests (test_core_safety.cpp) and the core fuzzer (fuzz/fuzz_core.cpp), so both hold
// the controller to the same limits.
#include <sharc/controller.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace sharc::test {

// Relative tolerance on the limits: the envelope is computed in floating point.
inline constexpr double kRelTol = 1e-9;

inline bool output_finite(const Output& o) {
  bool ok = all_finite(o.pose_command) && o.twist_command.linear.allFinite() &&
            o.twist_command.angular.allFinite() && o.acceleration_command.allFinite() &&
            o.force_base.allFinite() && o.x_target.allFinite() && std::isfinite(o.features.force_norm) &&
            std::isfinite(o.features.distance) && std::isfinite(o.features.angle);
  for (std::size_t k = 0; k < o.num_classes; ++k) ok = ok && std::isfinite(o.posteriors[k]);
  for (const auto& c : o.candidates)
    for (std::size_t k = 0; k < o.num_classes; ++k) ok = ok && std::isfinite(c.classification.posteriors[k]);
  return ok;
}

// Time that elapsed over a cycle, which every limit is checked against: the input's dt whenever it is
// a time (finite, > 0), also when the cycle was refused for another field or for a dt above max_dt;
// only a dt that is not a time at all (NaN, infinite, <= 0) leaves the nominal period as the best
// estimate. (Checking a refused cycle against the nominal period would hide hold steps braking at
// twice the limit when cycles come early.)
inline double elapsed_dt(const ControllerConfig& c, const Input& in) {
  return std::isfinite(in.dt) && in.dt > 0.0 ? in.dt : c.period;
}

// Checks every output against the envelope: finite, |v| <= v_max, |dv/dt| <= a_max, inside the box
// (or, for a session that started outside it, never further out),
// position continuous (moves at most |v| dt; in a tracking hold it may move onto the robot), the same for the rotation, a unit orientation; in a hold
// (any status but Ok) the speed does not grow; the counters never decrease (call counters_reset()
// after Controller::reset()).
class Monitor {
 public:
  struct Counts {
    long nonfinite = 0, velocity = 0, acceleration = 0, workspace = 0, jump = 0, angular = 0;
    long nonfinite_recovered = 0, hold = 0, counters = 0;
    [[nodiscard]] long total() const {
      return nonfinite + velocity + acceleration + workspace + jump + angular + nonfinite_recovered + hold +
             counters;
    }
  };

  explicit Monitor(const ControllerConfig& c) : c_(c), s_(c.safety) {}

  //! The speed and acceleration limits in force from this cycle on (Controller::live(): lowered by a
  //! live change); never above the configuration's, which stay the bound.
  void set_limits_in_force(double max_velocity, double max_acceleration) {
    s_.max_velocity = std::min(c_.safety.max_velocity, max_velocity);
    s_.max_acceleration = std::min(c_.safety.max_acceleration, max_acceleration);
  }

  void check(const Input& in, const Output& o, long step) {
    const SafetyConfig& s = s_;
    check_counters(o.counters, step);
    if (!output_finite(o)) {
      note(counts_.nonfinite, step, "non-finite output");
      return;  // nothing below is meaningful
    }
    if (o.status == Status::NonFiniteRecovered) note(counts_.nonfinite_recovered, step, "NonFiniteRecovered");
    const bool initialised = have_prev_ || o.status != Status::InvalidInput;
    if (!initialised) return;  // before the first valid input nothing moves
    const double dt = elapsed_dt(c_, in);
    const Vec3& v = o.twist_command.linear;
    const Vec3& w = o.twist_command.angular;
    const Vec3& p = o.pose_command.position;
    const Vec3 v_prev = have_prev_ ? v_prev_ : Vec3::Zero();
    const Vec3 w_prev = have_prev_ ? w_prev_ : Vec3::Zero();
    max_accel_ = std::max(max_accel_, (v - v_prev).norm() / dt);
    if (v.norm() > s.max_velocity * (1 + kRelTol)) note(counts_.velocity, step, "|v| = " + num(v.norm()));
    if ((v - v_prev).norm() > s.max_acceleration * dt * (1 + kRelTol))
      note(counts_.acceleration, step,
           "|a| = " + num((v - v_prev).norm() / dt) + " m/s^2 at dt = " + num(dt) + " s, previous dt = " +
               num(dt_prev_) + " s, p = " + vec(p) + ", v_prev = " + vec(v_prev));
    // The box, widened to the first command of a session that started outside it (within
    // measured_position_margin: a robot handed over there); it never moves further out.
    if (!have_prev_) {
      box_min_ = s.workspace_min.cwiseMin(p);
      box_max_ = s.workspace_max.cwiseMax(p);
    }
    if ((p.array() < box_min_.array()).any() || (p.array() > box_max_.array()).any())
      note(counts_.workspace, step, "p = " + vec(p) + " outside the workspace");
    // In a tracking hold the command may restart from the measured pose of a robot in the box or
    // within safety.measured_position_margin of it (farther is a sensor fault), clamped into the box
    // and back from each wall the velocity heads for by its stopping distance, and move on from there
    // by at most |v| dt. Anywhere else it is a jump.
    Vec3 lo = s.workspace_min, hi = s.workspace_max;
    for (int i = 0; i < 3; ++i) {
      const double d_stop = v_prev[i] * v_prev[i] / (2.0 * s.max_acceleration / std::sqrt(3.0));
      if (v_prev[i] > 0.0) hi[i] = std::max(s.workspace_min[i], hi[i] - d_stop);
      if (v_prev[i] < 0.0) lo[i] = std::min(s.workspace_max[i], lo[i] + d_stop);
    }
    const Vec3 robot_in_box = in.pose_measured.position.cwiseMax(lo).cwiseMin(hi);
    const bool robot_near = distance_outside_workspace(s, in.pose_measured.position) <= s.measured_position_margin;
    const bool resynced = o.latch == Latch::TrackingError && robot_near &&
                          (p - robot_in_box).norm() <= v.norm() * dt * (1 + kRelTol) + 1e-15;
    if (have_prev_ && !resynced && (p - p_prev_).norm() > v.norm() * dt * (1 + kRelTol) + 1e-15)
      note(counts_.jump, step, "position moved " + num((p - p_prev_).norm()) + " m at |v| dt = " +
                                   num(v.norm() * dt) + " m (" + std::string(to_string(o.status)) + ", latch " +
                                   std::string(to_string(o.latch)) + ", to " + vec(p) + ", robot at " +
                                   vec(in.pose_measured.position) + ")");
    if (w.norm() > s.max_angular_velocity * (1 + kRelTol) ||
        (w - w_prev).norm() > s.max_angular_acceleration * dt * (1 + kRelTol) ||
        std::abs(o.pose_command.orientation.norm() - 1.0) > 1e-9)
      note(counts_.angular, step, "rotation limit, |w| = " + num(w.norm()));
    if (o.status != Status::Ok && v.norm() > v_prev.norm() * (1 + kRelTol) + 1e-12)
      note(counts_.hold, step, std::string("speed grew in a hold (") + std::string(to_string(o.status)) + "): |v| = " +
                                   num(v.norm()) + " m/s after " + num(v_prev.norm()) + " m/s");
    have_prev_ = true;
    v_prev_ = v;
    w_prev_ = w;
    p_prev_ = p;
    dt_prev_ = dt;
  }

  //! The controller was reset(): its counters restart from zero.
  void counters_reset() { have_counters_ = false; }

  [[nodiscard]] const Counts& counts() const { return counts_; }
  [[nodiscard]] const std::string& first() const { return first_; }
  [[nodiscard]] double max_accel() const { return max_accel_; }

 private:
  static std::string num(double x) {
    std::ostringstream s;
    s.precision(6);
    s << x;
    return s.str();
  }
  static std::string vec(const Vec3& v) { return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")"; }
  void check_counters(const Counters& now, long step) {
    if (have_counters_)
      Counters::visit_members([&](const FieldInfo& info, auto member) {
        if (now.*member < counters_prev_.*member) note(counts_.counters, step, std::string("counter ") +
                                                                          std::string(info.name) + " decreased");
      });
    counters_prev_ = now;
    have_counters_ = true;
  }
  void note(long& counter, long step, const std::string& what) {
    if (++counter == 1) first_ += "step " + std::to_string(step) + ": " + what + "\n";
  }

  ControllerConfig c_;
  SafetyConfig s_;  //!< c_.safety with the limits in force
  Counts counts_{};
  std::string first_;
  bool have_prev_ = false;
  Vec3 v_prev_{Vec3::Zero()}, w_prev_{Vec3::Zero()}, p_prev_{Vec3::Zero()};
  Vec3 box_min_{Vec3::Zero()}, box_max_{Vec3::Zero()};
  double dt_prev_ = 0.0;
  double max_accel_ = 0.0;
  bool have_counters_ = false;
  Counters counters_prev_{};
};

}  // namespace sharc::test
