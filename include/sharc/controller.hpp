#pragma once
//! The shared admittance controller (Fig. 2): one object that owns the whole pipeline
//!   input check -> wrench preprocessing -> safety latch -> decision layer (intention estimation, target
//!   prediction, Algorithm 1: mode and X_t) -> motion generator (Eq. 3-5) -> Eq. 7 blending ->
//!   admittance law (constant, or a variable-admittance baseline) -> energy tank -> admittance (Eq. 6)
//!   -> safety envelope
//! and every buffer it needs. Construct once (validates, may throw ConfigError); then call
//! `update()` every cycle: noexcept, allocation-free, returns a Status.

#include "sharc/admittance.hpp"
#include "sharc/blend.hpp"
#include "sharc/decision.hpp"
#include "sharc/energy_tank.hpp"
#include "sharc/intention.hpp"
#include "sharc/latch.hpp"
#include "sharc/learned_targets.hpp"
#include "sharc/live.hpp"
#include "sharc/motion.hpp"
#include "sharc/safety.hpp"
#include "sharc/status.hpp"
#include "sharc/targets.hpp"
#include "sharc/variable_admittance.hpp"
#include "sharc/wrench.hpp"

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace sharc {

// name, type, default, unit, bounds, description
#define SHARC_CONTROLLER_PARAMETERS(P) \
  P(period, double, 0.001, "s", above_to(0.0, 0.1), "nominal control period tau (1 kHz)")

//! The whole controller's configuration: one section per stage. Every value has a default (the one in
//! config/default.yaml); docs/PARAMETERS.md lists them all.
struct ControllerConfig {
  SHARC_PARAMETERS(SHARC_CONTROLLER_PARAMETERS)
  WrenchConfig wrench;
  AdmittanceConfig admittance;
  MotionConfig motion;
  IntentionConfig intention;
  TargetConfig targets;
  TargetLearningConfig target_learning;
  SharedConfig shared;
  TankConfig tank;
  SafetyConfig safety;

  //! The sections in document order, for the YAML reader, the dump and the docs.
  template <class Self, class Visitor>
  static void visit_sections(Self& self, Visitor&& visitor) {
    visitor.section(SectionInfo{"wrench", "preprocessing of the F/T reading (sensor frame -> base frame)"}, self.wrench);
    visitor.section(SectionInfo{"admittance", "the admittance law, Eq. 2 / Eq. 6"}, self.admittance);
    visitor.section(SectionInfo{"motion", "the autonomous motion generator, Eq. 3-5"}, self.motion);
    visitor.section(SectionInfo{"intention", "operator intention estimation, Sec. 4"}, self.intention);
    visitor.section(SectionInfo{"targets", "target prediction, Sec. 6"}, self.targets);
    visitor.section(SectionInfo{"target_learning", "targets from demonstration: dwells become candidate places"},
                    self.target_learning);
    visitor.section(SectionInfo{"shared", "the shared controller, Sec. 5 / Algorithm 1"}, self.shared);
    visitor.section(SectionInfo{"tank", "passivity guard: an energy tank on the autonomous motion"}, self.tank);
    visitor.section(SectionInfo{"safety", "the safety envelope, enforced inside the loop"}, self.safety);
  }

  //! Validates every section; throws ConfigError naming the first bad field.
  void validate() const;
};

//! Inputs of one cycle.
struct Input {
  double dt = 0.001;           //!< time since the previous update [s]
  Pose pose_measured{};        //!< measured end-effector pose, base frame
  Wrench wrench_sensor{};      //!< raw F/T reading in the sensor frame [N, N m]
  double sample_age = 0.0;     //!< age of that wrench reading [s]
};

// name, type, initial value, unit, description
#define SHARC_CONTROLLER_COUNTERS(F)                                                                      \
  F(cycles, std::uint64_t, 0, "", "control cycles run")                                                   \
  F(invalid_inputs, std::uint64_t, 0, "", "cycles refused for a non-finite or out-of-range input")        \
  F(stale_events, std::uint64_t, 0, "", "transitions into StaleSensor")                                   \
  F(protective_stops, std::uint64_t, 0, "", "transitions into ProtectiveStop")                            \
  F(tracking_holds, std::uint64_t, 0, "", "transitions into TrackingError: the robot did not follow")     \
  F(saturated_cycles, std::uint64_t, 0, "", "cycles where a safety limit shaped the motion")              \
  F(nonfinite_recoveries, std::uint64_t, 0, "", "recoveries from a non-finite state: the motion went passive") \
  F(tank_depletions, std::uint64_t, 0, "", "the energy tank ran empty: the autonomy faded to passive")

//! Event counters since construction (or reset): the controller's own, then the decision layer's.
struct Counters : DecisionCounters {
  SHARC_CONTROLLER_COUNTERS(SHARC_FIELD_MEMBER)

  template <class Visitor>
  static void visit_members(Visitor&& visitor) {
    using Self = Counters;
    SHARC_CONTROLLER_COUNTERS(SHARC_FIELD_POINTER)
    DecisionCounters::visit_members(visitor);
  }
  SHARC_FIELDS_BY_MEMBERS
};

// name, type, initial value, unit, description. The order is that of the replay table's columns.
#define SHARC_OUTPUT_FIELDS(F)                                                                                    \
  F(pose_command, Pose, {}, "m", "X_c with its orientation, base frame: the command to the robot")              \
  F(twist_command, Twist, {}, "m/s, rad/s", "X_c' and the angular velocity, base frame")                          \
  F(force_base, Vec3, Vec3::Zero(), "N", "operator force F_t the controller acted on, base frame; zero while holding") \
  F(features, Features, {}, "", "of the executed path, or of the leading candidate's while deciding")            \
  F(posteriors, Posteriors, {}, "", "filtered class posteriors belonging to `features` (num_classes of them)")    \
  F(behaviour, Behaviour, Behaviour::None, "", "the class of `features`")                                        \
  F(mode, Mode, Mode::Idle, "", "the controller's mode")                                                          \
  F(selected_target, int, -1, "", "index into the candidates, -1: none")                                          \
  F(features_target, int, -1, "", "candidate whose path `features` refer to, -1: none")                           \
  F(guidance, double, 1.0, "", "share of the guidance kept (1: none yielded to the operator)")                    \
  F(tracking_error, double, 0.0, "m", "distance of the measured position from the command's trail (safety.tracking_lag)")                                     \
  F(candidates, std::span<const CandidateState>, {}, "", "the candidates with their classification and belief")  \
  F(status, Status, Status::Ok, "", "of the cycle; anything but Ok: holding")                                      \
  F(acceleration_command, Vec3, Vec3::Zero(), "m/s^2", "X_c''")                                                   \
  /* Bias and tool weight removed, low-passed, before the deadband; reported also while holding (when      */   \
  /* force_base is zero), so a hold that does not release shows why. The newest sample the preprocessing   */   \
  /* took (kept while samples are stale or refused); zero while taring (no bias known yet).                */   \
  F(force_measured_base, Vec3, Vec3::Zero(), "N", "operator force as measured, base frame, also while holding")  \
  F(x_target, Vec3, Vec3::Zero(), "m", "X_t of the motion generator")                                            \
  F(reached_target, int, -1, "", "index of the candidate reached this cycle, else -1")                           \
  F(desired_velocity, Vec3, Vec3::Zero(), "m/s", "X_d' the admittance followed this cycle (blended, tank-scaled)") \
  F(damping, Vec3, Vec3::Zero(), "N s/m", "D of Eq. 6 this cycle, per base axis (the law's)")                    \
  F(mass, Vec3, Vec3::Zero(), "kg", "M of Eq. 6 this cycle, per base axis")                                       \
  F(tank_level, double, 0.0, "J", "energy tank level (measured even when tank.enabled is false)")                \
  F(tank_depleted, bool, false, "", "the tank is empty: the autonomy is faded to passive")                        \
  /* -sum F . v_bar dt: negative while the operator does the work, positive only by what the controller    */   \
  /* (autonomy, a growing mass) added.                                                                     */   \
  F(port_energy, double, 0.0, "J", "net energy the robot gave the operator's hand since reset")                  \
  F(saturated, bool, false, "", "a safety limit shaped this cycle's motion")                                      \
  F(latch, Latch, Latch::None, "", "the latched hold, if any (ends after the release check)")                     \
  F(release_elapsed, double, 0.0, "s", "how long the force has been at most safety.release_force")              \
  F(num_classes, std::size_t, 0, "", "classes of the model (0 without one): the length of `posteriors`")         \
  F(counters, Counters, {}, "", "event counters since construction or reset")

//! Outputs of one cycle.
struct Output {
  SHARC_FIELDS(Output, SHARC_OUTPUT_FIELDS)
};

class Controller {
 public:
  //! `model` may be empty: the controller then runs without intention estimation (behaviour None;
  //! targets only by select_target()). Throws ConfigError for an invalid `config`.
  explicit Controller(const ControllerConfig& config, std::optional<MlpModel> model = std::nullopt);

  //! One control cycle, in the order data flows: check the input, preprocess the wrench, supervise
  //! (the safety latch), decide (mode and X_t), motion (Eq. 3-5), blend (Eq. 7), admittance (Eq. 6),
  //! envelope. The first valid input initialises X_c at the measured pose.
  Status update(const Input& input, Output& output) noexcept;

  //! Restarts at `pose`: clears motion, selection, latches, counters; begins taring if configured.
  void reset(const Pose& pose) noexcept;
  //! Replaces the given candidate targets (at most kMaxCandidates); false if refused. With
  //! targets.source learned they are kept but not used; with both, the learned ones follow them.
  bool set_candidates(std::span<const Vec3> positions) noexcept;
  //! The learned places come from `store` from now on (nullptr: the controller's own, seeded from
  //! targets.learned). The store must outlive its use here; it keeps its own target_learning settings.
  void attach_target_store(LearnedTargetStore* store) noexcept;
  //! The last measured position becomes a learned candidate at once; false before any valid input.
  bool teach_target() noexcept;
  //! Forgets every learned place.
  void forget_learned_targets() noexcept;
  //! Selects a target explicitly (index into the candidates); false if out of range.
  bool select_target(int index) noexcept;
  //! Drops the current target and starts a new decision.
  void clear_target() noexcept;
  //! Switches the H-L control on (shared) or off (passive, pure admittance) at run time.
  void set_shared_enabled(bool enabled) noexcept;
  //! Re-estimates the force-sensor bias over the next wrench.tare_samples samples (holding meanwhile);
  //! the hold then ends through the release check, like start-up (Latch::AwaitingRelease). Refused
  //! (returns false, nothing changes) while the measured force is above safety.release_force: a tare
  //! under a push would make the push the new zero, and the robot would drift once the hand lets go.
  bool request_tare() noexcept;

  //! Live parameters (sharc/live.hpp), from any thread but the control thread, while update() runs:
  //! `change(LiveParameters&)` edits the last accepted values and returns "" or a refusal; the result is
  //! validated like the YAML (check_live) and, if it passes, taken in at the top of the next update().
  //! Returns "" or the message naming the field; a refused change changes nothing. M and D are then
  //! brought in by the rule of step_admittance_toward(), the speed limit by lower_speed_limit(), a lower
  //! acceleration limit by lower_acceleration_limit().
  template <class Change>
  std::string stage_live(Change&& change) {
    return mailbox_->stage(*config_, std::forward<Change>(change));
  }
  //! One live parameter by its YAML key ("admittance.damping", "admittance.damping[0]",
  //! "safety.max_velocity", "shared.enabled"); see stage_live().
  std::string set_live(std::string_view name, double value);
  std::string set_live(std::string_view name, const Vec3& value);
  std::string set_live(std::string_view name, bool value);
  //! The last accepted live values (staging side; in force from the next cycle, M and D on their way).
  [[nodiscard]] LiveParameters live_accepted() const { return mailbox_->accepted(); }
  //! The live values this cycle used (control thread): M and D and the speed and acceleration limits as
  //! far as they came.
  [[nodiscard]] LiveParameters live() const noexcept;

  //! The configuration the controller was built from (the live part as it started: see live()).
  [[nodiscard]] const ControllerConfig& config() const noexcept { return *config_; }
  [[nodiscard]] const IntentionEstimator& intention() const noexcept { return intention_; }
  [[nodiscard]] const DecisionLayer& decision() const noexcept { return decision_; }
  [[nodiscard]] const EnergyTank& tank() const noexcept { return guard_.tank(); }
  [[nodiscard]] bool shared_enabled() const noexcept { return decision_.shared_enabled(); }
  //! The operator's wrench the admittance acted on this cycle, base frame: bias, tool load and deadband
  //! removed, low-passed; zero while holding (Output::force_base is its force).
  [[nodiscard]] const Wrench& operator_wrench_base() const noexcept { return operator_wrench_base_; }
  [[nodiscard]] std::span<const CandidateState> candidates() const noexcept { return decision_.candidates().states(); }
  //! The learned places (the attached store's, or the controller's own).
  [[nodiscard]] const LearnedTargetStore& learned_targets() const noexcept { return store(); }
  //! Whether candidate `index` (of candidates()) is a learned place rather than a given one: with
  //! targets.source learned every candidate is, with both those after the given ones.
  [[nodiscard]] bool candidate_learned(std::size_t index) const noexcept {
    const TargetSource source = config_->targets.source;
    return index < candidates().size() &&
           (source == TargetSource::Learned || (source == TargetSource::Both && index >= given_count_));
  }
  [[nodiscard]] const DwellDetector& dwell_detector() const noexcept { return dwell_; }

 private:
  //! The command the admittance stage asks of the envelope.
  struct Request {
    Vec3 acceleration{Vec3::Zero()};    //!< X_c'' [m/s^2]
    Vec3 alpha{Vec3::Zero()};           //!< angular acceleration [rad/s^2]
    Vec3 autonomy_force{Vec3::Zero()};  //!< F_a as far as the passivity guard admitted it [N]
  };
  //! Targets from demonstration, once per cycle: the dwell detector sees the measured motion, a dwell
  //! goes to the store, operating time passes, and the candidates are refreshed when the store changed.
  //! `measured` is the cycle's measured pose (remembered for teach_target() when `valid`), `ok` whether
  //! the cycle ran (a stop during a hold is no dwell).
  void learn_targets(double dt, const Pose& measured, bool valid, double force_measured, bool ok) noexcept;
  //! The one place the decision layer's candidates are rebuilt: given, learned or both (targets.source).
  void refresh_candidates() noexcept;
  [[nodiscard]] LearnedTargetStore& store() noexcept { return attached_store_ ? *attached_store_ : own_store_; }
  [[nodiscard]] const LearnedTargetStore& store() const noexcept {
    return attached_store_ ? *attached_store_ : own_store_;
  }

  void initialise(const Pose& pose) noexcept;
  //! A live change posted by stage_live(), taken in at the cycle boundary.
  void take_live() noexcept;
  void apply_live(const LiveParameters& next) noexcept;
  //! Moves the in-force M and D toward the live target without letting the change shape the motion.
  void step_admittance_toward(double dt, const Vec3& force_base) noexcept;
  //! A lowered acceleration limit comes in as far as every axis can still brake for its wall within it.
  void lower_acceleration_limit() noexcept;
  //! A lowered speed limit follows the speed down within the acceleration limit.
  void lower_speed_limit(double dt) noexcept;
  // The stages of update(), in order.
  [[nodiscard]] bool check(const Input& input, double& dt) const noexcept;
  [[nodiscard]] Findings preprocess(const Input& input, bool valid, double dt, Wrench& w_op) noexcept;
  //! Distance of the measured position from the command's trail [m]: whether the robot follows X_c.
  double measure_tracking_error(double dt, const Pose& measured) noexcept;
  [[nodiscard]] Status supervise(const Input& input, bool valid, double dt, const Findings& findings) noexcept;
  //! A TrackingError hold: the command follows the robot while it is not at rest or not near it.
  void resync_to_robot(const Pose& measured, double tracking_error) noexcept;
  [[nodiscard]] Mode decide(bool ok, double dt, const Vec3& force_base) noexcept;
  void generate_motion(Mode mode, double dt) noexcept;
  [[nodiscard]] Request admittance(double dt, const Wrench& w_op) noexcept;
  [[nodiscard]] Request hold_request(double dt) noexcept;
  //! Limits and integrates the state; false if it had to recover from a non-finite value.
  bool envelope(const Request& request, double dt, bool ok) noexcept;
  void book(double dt, const Vec3& velocity_before, const Vec3& force_base, const Vec3& autonomy_force) noexcept;
  //! The decision layer's counters into counters_, after anything that may change them.
  void note_decision_events() noexcept;
  void fill_output(Output& output, Status status) const noexcept;

  //! The validated configuration every stage reads (the model; the members below are the data). It never
  //! changes after construction, and copies of a controller share it. Parameters that are to change while
  //! running belong beside it: a fixed-size part per controller, swapped at the top of update().
  std::shared_ptr<const ControllerConfig> config_;
  WrenchPreprocessor wrench_;
  IntentionEstimator intention_;
  DecisionLayer decision_;
  MotionGenerator motion_;
  SwitchBlender blender_;
  SafetyLatch latch_;
  CommandTrail trail_;  //!< the tracking check's reference (safety.tracking_lag)
  VariableAdmittance variable_;
  PassivityGuard guard_;
  //! The envelope's limits in force: the configuration's, with the live speed and acceleration limits.
  SafetyConfig safety_;
  LiveParameters live_;          //!< the live targets in force (M, D: where they are heading)
  LiveMailboxHandle mailbox_;    //!< changes staged off the control thread
  bool admittance_ramp_ = false; //!< M or D still on its way to live_

  // Targets from demonstration (targets.source learned or both).
  DwellDetector dwell_;
  LearnedTargetStore own_store_;
  LearnedTargetStore* attached_store_ = nullptr;
  std::uint64_t store_revision_ = 0;  //!< of the store when the candidates were last refreshed
  std::array<Vec3, kMaxCandidates> given_{};  //!< targets.candidates or set_candidates()'s
  std::size_t given_count_ = 0;
  std::array<Vec3, kMaxCandidates> merged_{};  //!< scratch: given then learned
  Vec3 last_measured_{Vec3::Zero()};
  bool has_measured_ = false;

  bool initialised_ = false;
  ForceHistory force_history_{};  //!< the rich inputs' force rate and push age (a rich model only)
  CompliantState state_{};
  DesiredMotion desired_command_{};  //!< blended X_d motion fed to the admittance
  Wrench operator_wrench_base_{};
  Mode mode_ = Mode::Idle;           //!< of the previous cycle: a change starts an Eq. 7 transition
  double tracking_error_ = 0.0;
  bool saturated_ = false;
  Counters counters_{};
};

}  // namespace sharc
