#pragma once
//! The decision layer: from the operator's intention to the controller's mode and target X_t
//! (Algorithm 1, Sec. 6). One class owns all of a decision's state: the candidates, their
//! classifications and belief, the selection and its executed path, the Opposite and override timers,
//! settling on a reached target.
//!
//! Beyond the paper, so that shared control never fights the operator (docs/ARCHITECTURE.md):
//! - guidance yields: the pull toward X_t fades as the operator's force against it grows, so holding the
//!   robot off its course never takes more than shared.yield_full;
//! - an operator who keeps the guidance yielded overrides the selection, and the decision restarts over
//!   all candidates (an opposed target is selectable again, as in the paper);
//! - with the belief rule (targets.prediction), the selection follows a posterior over the candidates:
//!   chosen when confident, replaced or given up when the evidence turns.

#include "sharc/fields.hpp"
#include "sharc/intention.hpp"
#include "sharc/parameters.hpp"
#include "sharc/path.hpp"
#include "sharc/status.hpp"
#include "sharc/targets.hpp"

#include <cstdint>
#include <span>

namespace sharc {

// name, type, default, unit, bounds, description
#define SHARC_SHARED_PARAMETERS(P)                                                                           \
  P(enabled, bool, true, "", finite(), "false = H-L control disabled: pure admittance, the paper's passive mode P") \
  P(transition_time, double, 0.2, "s", at_least(0.0), "gamma of Eq. 7, the smoothing of mode switches; 0 = off") \
  P(restart_on_opposite, bool, true, "", finite(), "a persistent Opposite drops a predicted target (Sec. 6)") \
  P(yield_onset, double, 10.0, "N", at_least(0.0),                                                          \
    "guidance yields once the operator's force against it exceeds this ...")                               \
  P(yield_full, double, 25.0, "N", above(0.0), "... and is gone at this force: the robot then only follows the operator") \
  P(override_time, double, 1.0, "s", above(0.0),                                                           \
    "guidance yielding this long (net of the time it does not) is an override: the selection is dropped, the decision restarts") \
  P(mode_confirm_time, double, 0.2, "s", at_least(0.0),                                                   \
    "Alg. 1: the mode follows a new class on the executed path once that class's mode has persisted this long; 0 = at once")

struct SharedConfig {
  SHARC_PARAMETERS(SHARC_SHARED_PARAMETERS)

  void validate() const;
};

//! What one cycle of the decision layer is given.
struct DecisionInput {
  double dt = 0.001;                        //!< [s]
  Vec3 x_c{Vec3::Zero()};                   //!< compliant position [m]
  Vec3 force_base{Vec3::Zero()};            //!< operator force F_t after preprocessing [N]
  Vec3 operator_velocity{Vec3::Zero()};     //!< the motion F_t alone induces, F_t / D [m/s]
  bool tank_depleted = false;               //!< the energy tank is empty: the mode is Passive
  RichCycle rich{};                         //!< what a rich model reads besides the features
};

// name, type, initial value, unit, description
#define SHARC_DECISION_COUNTERS(F)                                                                        \
  F(targets_selected, std::uint64_t, 0, "", "targets selected (Algorithm 1, or the belief rule)")         \
  F(targets_reached, std::uint64_t, 0, "", "selected targets reached")                                    \
  F(decision_restarts, std::uint64_t, 0, "", "decisions restarted after a persistent Opposite (Sec. 6)")  \
  F(target_switches, std::uint64_t, 0, "", "belief rule: another candidate replaced the selected one")    \
  F(targets_released, std::uint64_t, 0, "", "belief rule: the selected candidate lost the operator's belief") \
  F(overrides, std::uint64_t, 0, "", "the operator kept the guidance yielded: the selection was dropped")

//! Events of the decision layer since construction or reset.
struct DecisionCounters {
  SHARC_FIELDS(DecisionCounters, SHARC_DECISION_COUNTERS)
};

//! Where Algorithm 1 stands (docs/ARCHITECTURE.md draws the transitions). Exactly one candidate is
//! selected while Executing, none otherwise.
enum class DecisionPhase : std::uint8_t {
  Deciding,             //!< no target: the selection rule watches the candidates (Sec. 6); mode Idle
  Executing,            //!< the selected target's path is executed (Alg. 1, lines 2-15)
  Settling,             //!< a target was just reached: X_t holds it until the operator pushes; mode Idle
  PassiveAfterRestart,  //!< a persistent Opposite dropped the target: deciding again, passive (Alg. 1, 3-5)
};

//! What moves the decision from one phase to another: the input of DecisionLayer::transition.
enum class DecisionEvent : std::uint8_t {
  Cleared,     //!< reset, new candidates, clear(), shared control on/off -> Deciding
  Selected,    //!< a selection rule or select() chose a candidate -> Executing
  Switched,    //!< belief rule: another candidate replaced the selected one -> Executing
  Released,    //!< belief rule: the selected candidate lost the belief -> Deciding (the belief kept)
  Reached,     //!< the target is within reach_tolerance (Alg. 1, line 2) -> Settling
  Opposed,     //!< Opposite persisted for decision_time (Sec. 6) -> PassiveAfterRestart
  Overridden,  //!< the guidance stayed yielded for override_time -> Deciding
  Pushed,      //!< settling ends: the operator pushes (or the mode is not Idle) -> Deciding
};

class DecisionLayer {
 public:
  //! `targets` and `shared` are the controller's validated configuration (ControllerConfig::validate);
  //! the layer reads them in place and must not outlive them.
  DecisionLayer(const TargetConfig& targets, const SharedConfig& shared, const IntentionEstimator& intention);
  DecisionLayer(TargetConfig&&, const SharedConfig&, const IntentionEstimator&) = delete;
  DecisionLayer(const TargetConfig&, SharedConfig&&, const IntentionEstimator&) = delete;

  //! Forgets every decision and its counters: no target, Idle, X_t = `x_c`.
  void reset(const Vec3& x_c) noexcept;
  //! Replaces the candidate targets (at most kMaxCandidates, finite); false if refused. Drops the target.
  bool set_candidates(std::span<const Vec3> positions, const Vec3& x_c) noexcept;
  //! Selects candidate `index` explicitly; false if out of range.
  bool select(int index, const Vec3& x_c) noexcept;
  //! Drops the target; a new decision starts at `x_c`.
  void clear(const Vec3& x_c) noexcept;
  //! H-L control on (shared) or off (passive); a change drops the target.
  void set_shared_enabled(bool enabled, const Vec3& x_c) noexcept;
  //! The thresholds of the decision that may change live (a copy of the TargetConfig's).
  struct Thresholds {
    double decision_time = 0.0;   //!< [s]
    double belief_select = 0.0;
    double belief_switch = 0.0;
    double belief_release = 0.0;
  };
  //! Live change of the thresholds (validated by the caller).
  void set_thresholds(const Thresholds& thresholds) noexcept { thresholds_ = thresholds; }
  [[nodiscard]] const Thresholds& thresholds() const noexcept { return thresholds_; }
  //! A safety hold: nothing is decided, the mode is Hold and X_t = `x_c`; the selection is kept.
  void hold(const Vec3& x_c) noexcept;
  //! One cycle: the executed path's class (Alg. 1), prediction (Sec. 6), mode and X_t.
  void update(const DecisionInput& in, const IntentionEstimator& intention) noexcept;

  [[nodiscard]] DecisionPhase phase() const noexcept { return phase_; }
  //! The controller's mode this cycle; the one place it is decided (an empty tank included).
  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] const Vec3& x_target() const noexcept { return x_target_; }
  //! Behaviour on the executed path (None while nothing is executed).
  [[nodiscard]] Behaviour executed_behaviour() const noexcept { return executed_.behaviour; }
  [[nodiscard]] const ClassificationState& executed() const noexcept { return executed_; }
  [[nodiscard]] int selected() const noexcept { return candidates_.selected(); }
  //! The candidate reached this cycle, else -1.
  [[nodiscard]] int reached() const noexcept { return reached_; }
  //! Share of the guidance kept this cycle, 1: none yielded, 0: the robot only follows the operator.
  [[nodiscard]] double guidance() const noexcept { return guidance_; }
  [[nodiscard]] bool shared_enabled() const noexcept { return shared_enabled_; }
  [[nodiscard]] const CandidateSet& candidates() const noexcept { return candidates_; }
  [[nodiscard]] const DecisionCounters& counters() const noexcept { return counters_; }
  //! The candidate whose classification the controller reports: the executed one, or while deciding
  //! the leading one (most believed, or most Coinciding with the paper's rule); -1 without candidates.
  [[nodiscard]] int reported_candidate(const IntentionEstimator& intention) const noexcept;

 private:
  //! The one place the phase changes: counts the event, resets what the new phase starts from.
  //! `index`: the candidate selected (Selected, Switched).
  void transition(DecisionEvent event, const Vec3& x_c, int index = -1) noexcept;
  //! A new decision from `x_c` over all candidates; `armed`: a selection may follow at once.
  void restart(const Vec3& x_c, bool armed) noexcept;
  //! No selection and no executed path; timers from zero. The belief is kept.
  void forget_execution() noexcept;
  //! Alg. 1, line 2: reaching the target ends it; else the executed path is classified.
  void follow_executed_path(const DecisionInput& in, const IntentionEstimator& intention) noexcept;
  int paper_rule(double dt, bool pushing) noexcept;
  void belief_rule(const Vec3& x_c) noexcept;
  //! Sec. 6: a persistent Opposite while executing restarts the decision.
  void watch_opposite(const DecisionInput& in, bool predicting) noexcept;
  //! Alg. 1's mode for the executed path's class, once it has lasted shared.mode_confirm_time.
  void confirm_executed_mode(double dt) noexcept;
  [[nodiscard]] Mode choose_mode() const noexcept;
  //! Alg. 1, lines 7-13: X_t for `mode`; ends settling once the operator pushes.
  void place_target(Mode mode, const DecisionInput& in) noexcept;
  //! The guidance yields to the operator's force; true if the yield lasted into an override.
  bool yield_guidance(Mode mode, const DecisionInput& in, bool predicting) noexcept;

  const TargetConfig* targets_config_;
  const SharedConfig* shared_config_;
  Thresholds thresholds_;
  CandidateSet candidates_;    //!< holds the selection (CandidateSet::selected)
  MlpWorkspace workspace_;     //!< classifier scratch for the executed path
  bool shared_enabled_ = true;

  DecisionPhase phase_ = DecisionPhase::Deciding;
  int reached_ = -1;
  Segment executed_path_{};    //!< position at selection -> target
  ClassificationState executed_{};
  bool armed_ = true;          //!< false after a reach until the operator lets go once
  double push_time_ = 0.0;     //!< [s] F_t has been at least targets.evidence_force, without a break
  Mode executed_mode_ = Mode::Active;  //!< the confirmed mode of the executed path's class
  double unconfirmed_time_ = 0.0;      //!< [s] the class has asked for another mode
  Vec3 settle_target_{Vec3::Zero()};
  int unique_candidate_ = -1;  //!< paper rule: the unique Coinciding candidate and for how long
  double unique_time_ = 0.0;
  double opposite_time_ = 0.0;
  double override_time_ = 0.0;
  double guidance_ = 1.0;
  Mode mode_ = Mode::Idle;
  Vec3 x_target_{Vec3::Zero()};
  DecisionCounters counters_{};
};

}  // namespace sharc
