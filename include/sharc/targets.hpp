#pragma once
//! The candidate targets (Sec. 6): a virtual linear trajectory from the position where the decision
//! started to every known candidate, each classified every cycle, and the target belief built from
//! them. Which candidate becomes the target is the decision layer's choice (sharc/decision.hpp).

#include "sharc/intention.hpp"
#include "sharc/path.hpp"

#include <array>
#include <span>
#include <string_view>
#include <vector>

namespace sharc {

//! Most candidate targets the controller holds: the capacity of its fixed candidate storage, so that
//! neither set_candidates() nor a copy of the controller allocates. Every candidate is classified every
//! cycle, so the update time grows with the count (docs/PERFORMANCE.md).
inline constexpr std::size_t kMaxCandidates = 32;
//! A candidate coordinate beyond this is a corrupt message, not a target [m].
inline constexpr double kMaxCandidateCoordinate = 1000.0;

//! How a target is predicted from the candidates' classifications.
enum class PredictionRule : std::uint8_t {
  Paper,   //!< Sec. 6: the one candidate that is Coinciding while no other is, for decision_time
  Belief,  //!< a posterior over the candidates; select when confident, give up or switch when it turns
};
[[nodiscard]] std::string_view to_string(PredictionRule r) noexcept;
[[nodiscard]] bool prediction_rule_from_string(std::string_view name, PredictionRule& out) noexcept;

//! Where the candidate targets come from.
enum class TargetSource : std::uint8_t {
  Given,    //!< targets.candidates, or set_candidates(): typed in
  Learned,  //!< the places the operator keeps dwelling at (sharc/learned_targets.hpp)
  Both,     //!< the given ones first, then the learned ones, up to kMaxCandidates in all
};
[[nodiscard]] std::string_view to_string(TargetSource s) noexcept;
[[nodiscard]] bool target_source_from_string(std::string_view name, TargetSource& out) noexcept;

//! A learned place as it is stored in the `targets:` block: where, how often visited, and how long ago
//! (operating time since the last visit).
struct LearnedPlace {
  Vec3 position{Vec3::Zero()};  //!< base frame [m]
  unsigned visits = 1;
  double idle = 0.0;            //!< [s]
};
using LearnedPlaces = std::vector<LearnedPlace>;

// name, type, default, unit, bounds, description
#define SHARC_TARGET_PARAMETERS(P)                                                                           \
  P(candidates, Points,                                                                                     \
    (Points{Vec3(0.55, 0.25, 0.30), Vec3(0.55, -0.25, 0.30), Vec3(0.40, 0.35, 0.30), Vec3(0.40, -0.35, 0.30)}), \
    "m", in(-kMaxCandidateCoordinate, kMaxCandidateCoordinate), "known candidate targets, base frame (at most 32)") \
  P(source, TargetSource, TargetSource::Given, "", finite(),                                                \
    "given: the candidates above; learned: the places the operator dwells at; both: given first, then learned") \
  P(learned, LearnedPlaces, LearnedPlaces{}, "m", in(-kMaxCandidateCoordinate, kMaxCandidateCoordinate),    \
    "learned places the session starts with (sharc targets writes them), base frame (at most 32)")           \
  P(predict, bool, true, "", finite(), "select the target the operator heads for (Sec. 6); false = only by request") \
  P(prediction, PredictionRule, PredictionRule::Belief, "", finite(),                                        \
    "paper: the unique Coinciding candidate (Sec. 6); belief: a posterior over the candidates, computed only with this rule (docs/ARCHITECTURE.md)") \
  P(decision_time, double, 0.1, "s", at_least(0.0),                                                         \
    "paper rule: a unique Coinciding (to select) must persist this long; both: an Opposite (to restart), counted once it is the mode (shared.mode_confirm_time)")   \
  P(reach_tolerance, double, 0.02, "m", above(0.0), "a target is reached within this distance")             \
  P(min_path_length, double, 0.05, "m", at_least(0.0), "candidates this close to the decision start are not selectable") \
  P(belief_evidence_time, double, 0.25, "s", above(0.0),                                                   \
    "belief: a classification's log-odds count once per this time (consecutive cycles are not independent)") \
  P(belief_memory_time, double, 1.0, "s", above(0.0),                                                      \
    "belief: accumulated evidence fades with this time constant (the operator may change goal)")           \
  P(belief_motion_scale, double, 0.05, "m", above(0.0),                                                    \
    "belief: a detour of this length on the way to a candidate, in the motion the operator induced, costs e^-1") \
  P(belief_select, double, 0.8, "", between(0.0, 1.0), "belief: a candidate this probable is selected")    \
  P(belief_switch, double, 0.9, "", between(0.0, 1.0), "belief: another candidate this probable replaces the selected one") \
  P(belief_release, double, 0.15, "", between(0.0, 1.0), "belief: a selected candidate less probable than this is given up") \
  P(evidence_force, double, 2.0, "N", at_least(0.0),                                                       \
    "both rules: a force F_t (after the deadband) below this says nothing of the goal: the belief keeps what it had, the paper rule's timer stops (docs/ARCHITECTURE.md)") \
  P(select_push_time, double, 0.1, "s", at_least(0.0),                                                     \
    "both rules: a selection needs F_t at least evidence_force for this long without a break, and the candidate read Coinciding (docs/ARCHITECTURE.md)")

struct TargetConfig {
  SHARC_PARAMETERS(SHARC_TARGET_PARAMETERS)

  void validate() const;
};

namespace detail {
//! The target belief's per-candidate quantities, one array each so that a vector kernel reads the
//! candidates as lanes; 8 slots of padding let whole vectors run past the last candidate.
struct BeliefLanes {
  static constexpr std::size_t kSlots = kMaxCandidates + 8;
  std::array<std::array<double, kSlots>, kMaxClasses> posteriors{};  //!< per class, per candidate
  std::array<double, kSlots> primed{};    //!< 1: the posteriors are valid, 0: not yet
  std::array<double, kSlots> x{}, y{}, z{};  //!< candidate positions, base frame [m]
  std::array<double, kSlots> direct{};    //!< [m] decision start -> candidate
  std::array<double, kSlots> evidence{};  //!< accumulated log-odds
  std::array<double, kSlots> score{};     //!< this cycle's log-posterior, then its exponential
};
}  // namespace detail

//! What the controller exposes of each candidate every cycle (for plots and ROS markers).
struct CandidateState {
  Vec3 position{Vec3::Zero()};
  Segment virtual_path{};            //!< decision start -> candidate
  ClassificationState classification{};
  //! P(the operator heads for this candidate), sums to 1 over the set. Computed with
  //! targets.prediction: belief only (its cost: docs/PERFORMANCE.md); 1/n with the paper's rule.
  double belief = 0.0;
  bool selectable = false;           //!< far enough from the decision start to be chosen
  bool selected = false;             //!< mirrors CandidateSet::selected(), for the adapters
};

//! The candidates, their virtual paths, classifications and belief. Fixed capacity; noexcept and
//! allocation-free after construction.
class CandidateSet {
 public:
  //! `config` must be valid (TargetConfig::validate) and outlive the set, which reads it in place. The
  //! classifier's scratch is sized for `intention`, the estimator every classify() must be given.
  CandidateSet(const TargetConfig& config, const IntentionEstimator& intention);
  CandidateSet(TargetConfig&&, const IntentionEstimator&) = delete;

  //! Replaces the candidates; false (nothing changed) for more than kMaxCandidates or a non-finite or
  //! absurd position. Starts a new decision at `x_c`.
  bool assign(std::span<const Vec3> positions, const Vec3& x_c) noexcept;
  //! A new decision from `x_c`: the virtual paths start there, posteriors and belief are forgotten.
  void restart(const Vec3& x_c) noexcept;
  //! Makes candidate `index` (or none, -1) the selected one.
  void mark_selected(int index) noexcept;
  //! The selected candidate, -1: none. The decision layer's selection is stored here only.
  [[nodiscard]] int selected() const noexcept { return selected_; }

  //! One cycle: while no force is applied and nothing is selected, the decision start follows the robot
  //! (Fig. 4(a): there is nothing to infer yet); every virtual path is classified (one batched pass), and
  //! the belief updated from the classifications and from the motion the operator induced, while the
  //! force is at least evidence_force (below it the belief is kept as it is). `rich`: what a rich model
  //! reads besides the features.
  void classify(double dt, const Vec3& x_c, const Vec3& force_base, const Vec3& operator_velocity, bool deciding,
                const IntentionEstimator& intention, const RichCycle& rich = {}) noexcept;

  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] bool empty() const noexcept { return count_ == 0; }
  [[nodiscard]] const CandidateState& operator[](std::size_t i) const noexcept { return candidates_[i]; }
  [[nodiscard]] std::span<const CandidateState> states() const noexcept { return {candidates_.data(), count_}; }
  [[nodiscard]] const Vec3& decision_start() const noexcept { return decision_start_; }
  //! The most believed candidate (the first of equals), -1 when there are none.
  [[nodiscard]] int most_believed() const noexcept { return most_believed_; }
  [[nodiscard]] const TargetConfig& config() const noexcept { return *config_; }

 private:
  void update_belief(double dt, const IntentionEstimator& intention) noexcept;
  void start_decision_at(const Vec3& x_c) noexcept;

  const TargetConfig* config_;
  int simd_width_ = 0;
  int selected_ = -1;
  std::array<CandidateState, kMaxCandidates> candidates_{};
  std::size_t count_ = 0;
  // Per-cycle scratch: all candidates are classified in one batched pass.
  std::array<Vec3, kMaxCandidates> positions_{};  //!< the candidates' positions, contiguous for the batch
  std::array<Features, kMaxCandidates> features_{};
  std::array<double, kNumMemoryInputs * kMaxCandidates> inputs_{};
  std::array<double, kMaxClasses * kMaxCandidates> raw_{};  //!< kMaxClasses posteriors per candidate
  int most_believed_ = -1;
  detail::BeliefLanes belief_{};  //!< the belief's per-candidate state and scratch, one array per quantity
  std::array<double, kMaxClasses> toward_{};               //!< per class: P(heading for the candidate)
  MlpWorkspace workspace_;
  Vec3 decision_start_{Vec3::Zero()};
  // The motion the operator induced since the decision started: the admittance's response to the
  // operator's force alone (F / D), its displacement and its path length.
  Vec3 operator_displacement_{Vec3::Zero()};
  double operator_path_ = 0.0;
  //! A rich model's input rows (kNumRichInputs per candidate), sized at construction; empty otherwise,
  //! when inputs_ holds them. Last, so that it moves none of the members the cycle reads.
  std::vector<double> rich_inputs_;
};

}  // namespace sharc
