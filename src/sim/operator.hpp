#pragma once
//! The simulated human operator: a hand holding the robot's handle. What the hand exerts is the sum of
//! what the operator means to do and what the arm's mechanics add to it:
//!
//!   F_hand = g(t) [ K(s) (x_ref - x) + D(s) (v_ref - v) + s F_intent + (1 - s) W ] + noise,  |F| <= F_max
//!
//! x, v: the true end-effector position and velocity. s in [0, 1]: the arm's activation (1 while the
//! operator acts, 0 while the arm rests on the handle and is carried), which sets the arm's impedance
//! K(s), D(s) between the relaxed and the co-contracted arm and the reference (x_ref, v_ref) between
//! the relaxed arm's lagging posture and the handle as felt (docs/LEARNING.md, section 1, has the
//! assumptions and their sources). W: the share of the hand's weight that rests on a relaxed grip.
//! g(t): the grip closing after first contact. Noise: an Ornstein-Uhlenbeck force fluctuation and
//! physiological tremor. Voluntary events follow the user's reaction time; while in contact the hand
//! feels the handle with the long-latency reflex's 60 ms delay and extrapolates what it felt.
//!
//! Two ways of acting:
//! - act(): one intention class of the paper's Table 1 while the robot moves along a planned segment,
//!   the paper's training protocol (Sec. 4). As in the lab's recordings, an operator acting out a class
//!   alternates pushes and rests with the hand on the handle: a push is a force intent (magnitude and
//!   direction wander slowly), a rest is the relaxed arm carried by the robot (drag and resting weight).
//!     accompany            touching without contributing: the arm follows the handle, a small force
//!     opposite             pushes against the planned direction
//!     coinciding           pushes along the planned direction
//!     coinciding_deviation pushes toward a point off the path (still forward of it), so the push turns
//!                          toward the path's direction as the robot moves out
//! - reach(): goal-directed, for the case study and the passive-session calibration. The operator
//!   controls intermittently: every re-planning interval it takes where the handle is as the start of
//!   the rest of its plan and launches one sub-movement (a log-normal speed profile) toward the goal,
//!   covering a share of the distance not yet planned but no more than its preferred speed allows. The
//!   overlapping sub-movements give a fast rise, a plateau while the goal is far and a decline near it;
//!   an aim bias that each re-plan reduces curves the path; a move may pause part way or start toward
//!   a wrong point. A re-plan starts from the state seen (optimal feedback control has no desired
//!   trajectory to return to): a handle moving toward the goal faster than planned is taken into the
//!   plan, its extra speed expected to fade over carry_time. The hand follows the plan with a learned model of the load (the force the robot's
//!   admittance needs, minus the motion the operator has felt the robot make by itself) plus the
//!   co-contracted arm's impedance around the plan, so a robot moving on another speed profile is felt
//!   until the next re-plan.
//!   While the robot carries the hand toward the operator's own goal (its own motion, as felt, heads
//!   for the goal faster than carried_speed), the hand may let go: at let_go_rate per second carried,
//!   for about let_go_time, either off the handle or resting on it with touch_force. It returns when
//!   that time is up or as soon as the robot no longer carries it there, the grip closing again over
//!   rise_time and the plan starting afresh from the handle (docs/SIMULATION.md).
//!   Behind an arm that follows the command late (set_load's response_delay), all of this acts on the
//!   handle as the operator's own force will have put it: a forward model of its own action.

#include "sharc/parameters.hpp"
#include "sharc/path.hpp"
#include "sharc/types.hpp"

#include "sharc/random.hpp"

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string_view>

namespace sharc::sim {

//! Intention classes of Table 1, in the paper's order (its class ids #0..#3).
enum class Intention : std::uint8_t { Accompany = 0, Opposite, Coinciding, CoincidingDeviation };
inline constexpr std::size_t kNumIntentions = 4;
inline constexpr std::array<Intention, kNumIntentions> kIntentions{
    Intention::Accompany, Intention::Opposite, Intention::Coinciding, Intention::CoincidingDeviation};

//! Dataset label of an intention ("accompany", "opposite", "coinciding", "coinciding_deviation").
[[nodiscard]] std::string_view to_string(Intention i) noexcept;

//! The move length at which a reach's preferred speed is `reach_speed` [m]; longer moves are faster
//! (speed_amplitude_exponent).
inline constexpr double kReachReferenceLength = 0.5;

// name, type, default, unit, bounds, description (docs/LEARNING.md, section 1, gives each one's source).
#define SHARC_USER_PARAMETERS(P) \
  P(hand_stiffness, double, 350.0, "N/m", at_least(0.0), "K_h of the active, co-contracted arm holding the handle") \
  P(hand_damping, double, 20.0, "N s/m", at_least(0.0), "D_h of the active arm") \
  P(relaxed_stiffness, double, 40.0, "N/m", at_least(0.0), "K of the relaxed arm resting on the handle") \
  P(relaxed_damping, double, 4.0, "N s/m", at_least(0.0), "D of the relaxed arm") \
  P(follow_time, double, 0.15, "s", at_least(0.0), "lag of the relaxed arm's posture behind the carried hand") \
  P(hand_weight, double, 1.0, "N", at_least(0.0), "weight resting on the handle through a relaxed grip") \
  P(force_noise, double, 0.5, "N", at_least(0.0), "std of the slow force fluctuation, per axis, at no force") \
  P(force_noise_ratio, double, 0.05, "", at_least(0.0), "the force fluctuation grows by this fraction of the force meant (signal-dependent noise)") \
  P(tremor_amplitude, double, 0.3, "N", at_least(0.0), "physiological tremor amplitude") \
  P(tremor_frequency, double, 9.0, "Hz", at_least(0.0), "physiological tremor frequency (8-12 Hz)") \
  P(max_force, double, 90.0, "N", at_least(0.0), "largest voluntary force") \
  P(reaction_time, double, 0.2, "s", at_least(0.0), "perception-to-action delay") \
  P(rise_time, double, 0.15, "s", at_least(0.0), "minimum-jerk onset of a push, and the grip closing") \
  P(release_time, double, 0.25, "s", at_least(0.0), "minimum-jerk end of a push") \
  P(push_force, double, 20.0, "N", at_least(0.0), "force pushing along or across the path") \
  P(oppose_force, double, 28.0, "N", at_least(0.0), "force pushing against the planned motion") \
  P(deviate_force, double, 30.0, "N", at_least(0.0), "force pushing off the path") \
  P(touch_force, double, 0.4, "N", at_least(0.0), "resting force while only accompanying") \
  P(push_time, double, 1.5, "s", at_least(0.0), "duration of one push") \
  P(rest_time, double, 0.8, "s", at_least(0.0), "duration of a rest between pushes") \
  P(force_wander, double, 0.25, "", at_least(0.0), "relative std of a push's slow magnitude wander") \
  P(aim_error, double, 0.2, "rad", at_least(0.0), "std of the direction error of a push") \
  P(aim_wander, double, 0.08, "rad", at_least(0.0), "std of the slow direction wander within a push") \
  P(deviation_angle, double, 1.35, "rad", at_least(0.0), "initial angle of a deviating push from the planned direction") \
  P(deviation_distance, double, 0.14, "m", at_least(0.0), "lateral offset a deviating push aims for") \
  P(reach_speed, double, 0.13, "m/s", at_least(0.0), "speed a move of kReachReferenceLength settles at while the goal is far") \
  P(stroke_duration, double, 1.5, "s", at_least(0.0), "duration of one sub-movement (central 98 %)") \
  P(stroke_log_spread, double, 0.45, "", at_least(0.0), "sigma of the sub-movements' log-normal speed profiles") \
  P(stroke_gain, double, 0.35, "", at_least(0.0), "share of the distance still unplanned one sub-movement covers") \
  P(amplitude_error, double, 0.05, "", at_least(0.0), "relative std of a sub-movement's amplitude") \
  P(path_curvature, double, 0.25, "rad", at_least(0.0), "size of a move's initial aim bias about the vertical") \
  P(aim_decay, double, 0.85, "", at_least(0.0), "share of the aim bias left after each re-plan") \
  P(replan_interval, double, 0.3, "s", at_least(0.0), "intermittent re-planning period, one sub-movement each") \
  P(lift_height, double, 0.0, "m", at_least(0.0), "a move's aim point rises this much while most of it is ahead (0: off, not yet calibrated; docs/SIMULATION.md)") \
  P(hesitation_rate, double, 0.15, "", at_least(0.0), "probability that a move pauses part way") \
  P(reaim_rate, double, 0.1, "", at_least(0.0), "probability that a move starts toward a wrong point") \
  P(load_model_error, double, 0.1, "", at_least(0.0), "std of the relative error of the learned load damping") \
  P(adaptation_time, double, 0.4, "s", at_least(0.0), "time to perceive motion the robot makes by itself") \
  P(carry_time, double, 0.4, "s", at_least(0.0), "a re-plan expects extra speed seen toward the goal to go on this long") \
  P(opposite_aim_factor, double, 0.3, "", at_least(0.0), "an opposing push's aim error relative to aim_error") \
  P(speed_amplitude_exponent, double, 0.67, "", at_least(0.0), "a move's preferred speed grows as its length to this power (the real passive session's fit; 0: one speed for every move)") \
  P(let_go_rate, double, 0.6, "1/s", at_least(0.0), "while the robot carries the hand toward the goal, how often the hand lets go (per second carried; 0: never)") \
  P(let_go_time, double, 1.5, "s", at_least(0.0), "median duration of one let-go (log-normal, log-std 0.5); the hand returns sooner once the robot stops carrying") \
  P(let_go_rest_share, double, 0.5, "", in(0.0, 1.0), "share of the let-gos in which the hand rests lightly on the handle (touch_force) instead of coming off") \
  P(carried_speed, double, 0.05, "m/s", at_least(0.0), "the robot's own speed toward the goal, as felt, above which the hand counts as carried")

//! Parameters of one simulated user, each also the population's median (`operator.median`) and
//! log-spread (`operator.spread`) in the configuration.
struct UserParams {
  SHARC_PARAMETERS(SHARC_USER_PARAMETERS)
};

//! A population of users: every parameter is log-normal around `median` with log-standard deviation
//! `spread` (0: everyone equal), clamped to a plausible range.
struct UserPopulation {
  UserParams median{};
  UserParams spread = default_spread();

  //! The parameters of user `user_id` in the population seeded by `seed`: each user is its own random
  //! stream, so user 7 is the same whether 10 or 100 users are drawn.
  [[nodiscard]] UserParams draw(std::uint64_t seed, std::uint64_t user_id) const;
  //! The log-spreads of the documented population.
  [[nodiscard]] static UserParams default_spread();
  //! All spreads zero: every user is the median.
  [[nodiscard]] static UserParams no_spread();
};

//! The robot as the operator's hand feels it (base frame).
struct RobotState {
  Vec3 position{Vec3::Zero()};  //!< [m]
  Vec3 velocity{Vec3::Zero()};  //!< [m/s]
};

class Operator {
 public:
  enum class Phase : std::uint8_t {
    Idle,      //!< hands off, nothing to do
    Reacting,  //!< cued, not yet touching (reaction delay)
    Acting,    //!< in contact, acting out an intention or reaching
    Dwelling,  //!< reach done, hands off for the dwell time
    Done,      //!< reach and dwell finished
  };

  Operator(const UserParams& params, std::uint64_t seed);

  //! The robot's admittance as the operator has learned it in passive mode (damping [N s/m] and mass
  //! [kg] along each axis; the paper authors' 255 N s/m and 10 kg by default) and the speed it will
  //! not exceed however hard it is pushed [m/s] (the safety limit, 0.25 m/s by default). The user's
  //! own damping estimate is off by a factor drawn from load_model_error. `response_delay` [s]: how
  //! long the arm has been felt to take to follow the admittance's command (0: at once). Behind such
  //! a delay the operator acts on the handle as it will be once its own recent force has taken effect:
  //! an efference copy of that force through the learned admittance over the last response_delay is
  //! added to the felt position and velocity (a Smith predictor; Miall et al. 1993).
  void set_load(double damping, double mass, double max_speed = 0.25, double response_delay = 0.0);

  //! Starts acting out `intention` about the planned segment `path` (cue at time `t` [s]). From hands
  //! off, contact begins after the reaction time; already in contact, the hand stays on and a rest
  //! begins (a new segment, as in the lab's recordings).
  void act(Intention intention, const Segment& path, double t);
  //! Goal-directed mode: reach `goal` [m] (cue at `t`), let go once within `tolerance` [m] of it and
  //! slow, then dwell hands off for `dwell` [s]. Gives up (lets go) `give_up` [s] after the planned
  //! duration of the primary stroke.
  void reach(const Vec3& goal, double dwell, double t, double tolerance = 0.02, double give_up = 4.0);
  //! Lets go at once.
  void release();

  //! Advances to time `t` [s] (non-decreasing) with the robot's true state and returns the hand's force
  //! on the handle, base frame (torque zero). Zero whenever the hand is off.
  Wrench step(double t, const RobotState& robot);

  [[nodiscard]] Phase phase() const noexcept { return phase_; }
  [[nodiscard]] bool in_contact() const noexcept { return phase_ == Phase::Acting; }
  [[nodiscard]] Intention intention() const noexcept { return intention_; }
  [[nodiscard]] const UserParams& params() const noexcept { return params_; }
  //! act(): the arm's activation s (0 at rest, 1 in a push).
  [[nodiscard]] double activation() const noexcept { return activation_; }
  //! act(), deviation: the robot has been seen at the lateral offset aimed for.
  [[nodiscard]] bool holding_deviation() const noexcept { return holding_; }
  //! reach(): where the operator's plan has the handle now [m].
  [[nodiscard]] const Vec3& planned_position() const noexcept { return x_plan_; }
  //! reach(): sub-movements launched so far in this reach.
  [[nodiscard]] int strokes_planned() const noexcept { return strokes_total_; }
  //! reach(): the hand has let go (off the handle, or resting lightly on it) while carried.
  [[nodiscard]] bool letting_go() const noexcept { return let_go_; }
  //! reach(): the displacement [m] the operator expects its own force to cause that the arm has not
  //! yet made (zero without a response delay).
  [[nodiscard]] const Vec3& pending_displacement() const noexcept { return pending_; }
  //! Last force returned [N].
  [[nodiscard]] const Vec3& last_force() const noexcept { return last_force_; }

 private:
  enum class Mode : std::uint8_t { None, Intent, Reach };
  struct Sample {
    double t;
    Vec3 position;
    Vec3 velocity;
  };
  //! One planned sub-movement: displacement `amplitude` along a log-normal profile from time t0.
  struct Stroke {
    Vec3 amplitude{Vec3::Zero()};
    double t0 = 0.0, mu = 0.0, sigma = 0.3;
  };
  //! One control step of the efference copy: the command velocity the learned admittance gives the
  //! hand's force over (t - dt, t].
  struct Efference {
    double t;
    double dt;
    Vec3 velocity;
  };
  static constexpr double kProprioceptiveDelay = 0.06;  //!< [s]
  static constexpr double kAccelerationWindow = 0.05;   //!< [s]
  static constexpr std::size_t kMaxStrokes = 24;
  static constexpr double kShiftBlend = 0.1;  //!< [s], a re-plan's shift of the anchor fades in

  void perceive(double t, Vec3& position, Vec3& velocity) const;
  Vec3 random_unit();
  Vec3 perturb_direction(const Vec3& d, double std_rad);
  void begin_contact(double t, const Vec3& x_seen);

  // step(), in order: what the hand feels, the phase, the slow disturbances, the force of the mode.
  Vec3 sense(double t, const RobotState& robot, Vec3& velocity_seen);
  void advance_phase(double t, const Vec3& x_seen);
  void advance_disturbances(double dt, const Vec3& x_seen);
  Vec3 intent_force(double t, const Vec3& x_seen, const Vec3& v_seen, const RobotState& robot, double tremor);
  //! The hand's force while reaching; none once it lets go (arrived or given up).
  std::optional<Vec3> reach_force(double t, double dt, const Vec3& x_seen, const Vec3& v_seen,
                                  const RobotState& robot, double tremor);
  //! The efference copy: records the last force's command velocity and updates pending_, pending_rate_.
  void update_efference(double t, double dt);
  [[nodiscard]] Vec3 reach_wanted_velocity(const Vec3& v_plan, const Vec3& x_seen) const;
  // reach(): letting go while carried.
  [[nodiscard]] bool carried(const Vec3& x_seen) const;
  void update_let_go(double t, double dt, const Vec3& x_seen);
  //! Arrived at the goal (or given up): lets go and dwells.
  bool reach_arrived(double t, const RobotState& robot);

  // act(): bouts of pushing and resting.
  void schedule_rest(double t);
  void schedule_push(double t);
  [[nodiscard]] double push_activation(double t) const;
  Vec3 intent_direction(const Vec3& x_seen);

  // reach(): sub-movements and re-planning.
  Stroke make_stroke(double t_start, const Vec3& displacement);
  void start_reach(double t, const Vec3& from);
  void replan(double t, const Vec3& x_seen, const Vec3& v_seen);
  void plan_state(double t, Vec3& position, Vec3& velocity, Vec3& acceleration) const;
  [[nodiscard]] Vec3 plan_remaining(double t) const;

  UserParams params_;
  Rng rng_;
  Phase phase_ = Phase::Idle;
  Mode mode_ = Mode::None;
  Intention intention_ = Intention::Accompany;
  double t_cue_ = 0.0;
  double t_contact_ = 0.0;
  double t_last_ = 0.0;
  std::deque<Sample> history_;

  // The relaxed arm's posture, lagging the felt handle by follow_time.
  Vec3 x_follow_{Vec3::Zero()};
  Vec3 v_follow_{Vec3::Zero()};
  double activation_ = 0.0;

  // Intent mode.
  Segment path_{};
  Vec3 path_direction_{Vec3::UnitX()};
  Vec3 push_direction_{Vec3::UnitX()};  //!< unit direction of the push (aim error included)
  Vec3 lateral_{Vec3::UnitY()};         //!< deviation: unit direction away from the path
  double push_magnitude_ = 0.0;         //!< [N]
  double deviation_distance_ = 0.0;     //!< [m], this episode
  double deviation_lead_ = 0.0;         //!< [m], how far ahead of the closest point the push aims
  bool holding_ = false;
  bool pushing_ = false;
  double bout_start_ = 0.0, bout_end_ = 0.0;
  double bout_rise_ = 0.2, bout_fall_ = 0.25;
  double activation_at_bout_start_ = 0.0;
  Vec3 wander_{Vec3::Zero()};  //!< direction wander (perpendicular offset) [unitless]
  double magnitude_wander_ = 0.0;

  // Reach mode.
  Vec3 goal_{Vec3::Zero()};
  double dwell_ = 0.0;
  double tolerance_ = 0.02;
  double give_up_ = 4.0;
  double t_release_ = 0.0;
  double t_give_up_ = 0.0;
  std::array<Stroke, kMaxStrokes> strokes_{};
  std::size_t n_strokes_ = 0;
  int strokes_total_ = 0;
  Vec3 anchor_{Vec3::Zero()};         //!< the plan's origin: start of the move, moved at each re-plan
  Vec3 anchor_shift_{Vec3::Zero()};   //!< re-plan: shift of the anchor still being blended in
  double shift_start_ = 0.0;
  double next_replan_ = 0.0;
  double pause_until_ = -1.0;         //!< a hesitation: no new sub-movement until then
  double pause_at_ = -1.0;            //!< ... which starts when this much distance is left [m]
  double aim_bias_ = 0.0;             //!< [rad] about the vertical
  double cruise_speed_ = 0.0;         //!< this move's preferred speed [m/s]
  double reach_span_ = 0.0;           //!< horizontal distance to the goal when the move began [m]
  Vec3 x_plan_{Vec3::Zero()};
  Vec3 v_auto_{Vec3::Zero()};         //!< the robot's own motion as the operator has felt it [m/s]
  Vec3 carry_{Vec3::Zero()};          //!< re-plan: extra velocity toward the goal taken into the plan [m/s]
  Vec3 v_seen_at_replan_{Vec3::Zero()};
  double carry_start_ = 0.0;
  double load_damping_ = 255.0;       //!< learned load model [N s/m]
  double load_mass_ = 10.0;           //!< [kg]
  double load_max_speed_ = 0.25;      //!< [m/s]
  double load_factor_ = 1.0;          //!< this user's error on it
  double response_delay_ = 0.0;       //!< [s], the arm's lag behind the command as learned
  std::deque<Efference> efference_;   //!< the last response_delay of the efference copy
  Vec3 v_model_{Vec3::Zero()};        //!< the learned admittance's command velocity from the hand's force [m/s]
  Vec3 pending_{Vec3::Zero()};        //!< displacement commanded by the hand's force, not yet made [m]
  Vec3 pending_rate_{Vec3::Zero()};   //!< its rate [m/s]
  // Letting go while carried: its own random stream, so a user who is never carried (passive mode)
  // draws everything else as before.
  Rng let_go_rng_;
  bool let_go_ = false;               //!< the hand is off, or rests lightly, while carried
  bool let_go_resting_ = false;       //!< ... rests lightly (touch_force) rather than off
  double let_go_until_ = 0.0;         //!< [s]

  // Force disturbances.
  Vec3 fluctuation_{Vec3::Zero()};  //!< Ornstein-Uhlenbeck state [N]
  Vec3 tremor_axis_{Vec3::UnitZ()};
  double tremor_phase_ = 0.0;
  Vec3 last_force_{Vec3::Zero()};
};

//! Minimum-jerk position profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 for tau in [0, 1] (clamped),
//! and its derivative ds/dtau.
[[nodiscard]] double minimum_jerk(double tau) noexcept;
[[nodiscard]] double minimum_jerk_rate(double tau) noexcept;

//! Log-normal stroke profile (Plamondon's kinematic theory of rapid movements): the fraction of the
//! displacement done `t` [s] after the stroke's time origin, Phi((ln t - mu) / sigma), and its rate
//! (the log-normal density) [1/s] and the rate's derivative [1/s^2]. Zero for t <= 0.
[[nodiscard]] double lognormal_progress(double t, double mu, double sigma) noexcept;
[[nodiscard]] double lognormal_rate(double t, double mu, double sigma) noexcept;
[[nodiscard]] double lognormal_rate_derivative(double t, double mu, double sigma) noexcept;

}  // namespace sharc::sim
