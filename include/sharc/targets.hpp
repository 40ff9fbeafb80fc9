#pragma once
//! Target prediction (Sec. 6): a virtual linear trajectory from the position where the decision
//! started to every known candidate; the operator's intention is classified against each, and the one
//! candidate that is Coinciding while no other is becomes the target.

#include "sharc/intention.hpp"
#include "sharc/path.hpp"

#include <span>
#include <vector>

namespace sharc {

struct TargetConfig {
  std::vector<Vec3> candidates;     //!< known candidate targets, base frame [m]
  std::size_t max_candidates = 16;  //!< capacity reserved at construction (run-time updates fit in it)
  bool predict = true;              //!< Sec. 6 prediction; false: targets only by select_target()
  double decision_time = 0.1;       //!< a unique Coinciding (to select) or an Opposite (to restart) must
                                    //!< persist this long [s]
  double reach_tolerance = 0.02;    //!< target reached within this distance [m]
  double min_path_length = 0.05;    //!< candidates nearer the decision start are not selectable [m]

  void validate() const;
};

//! What the controller exposes of each candidate every cycle (for plots and ROS markers).
struct CandidateState {
  Vec3 position{Vec3::Zero()};
  Segment virtual_path{};            //!< decision start -> candidate
  ClassificationState classification{};
  bool selectable = false;           //!< may be chosen: far enough from the decision start, not rejected
  bool selected = false;
  bool rejected = false;             //!< opposed while executed; not chosen again in this decision
};

class TargetPredictor {
 public:
  explicit TargetPredictor(const TargetConfig& config);
  // Copies keep the reserved capacity (a plain vector copy would not), so a copy's set_candidates()
  // does not allocate either.
  TargetPredictor(const TargetPredictor& other);
  TargetPredictor& operator=(const TargetPredictor& other);
  TargetPredictor(TargetPredictor&&) noexcept = default;
  TargetPredictor& operator=(TargetPredictor&&) noexcept = default;

  //! Replaces the candidate set; fails (returns false, state unchanged) on more than max_candidates
  //! or a non-finite position. Clears any selection. Allocation-free within capacity.
  bool set_candidates(std::span<const Vec3> positions, const Vec3& x_c) noexcept;

  //! Classifies every candidate's virtual path; while deciding, moves the decision start with the robot
  //! as long as the operator applies no force, and selects a candidate once it has been the unique
  //! Coinciding one for decision_time (only if `allow_selection`). Returns the newly selected index or -1.
  int update(double dt, const Vec3& x_c, const Vec3& force_base, IntentionEstimator& intention,
             bool allow_selection) noexcept;

  //! Starts a new decision from `x_c` (no selection), forgetting earlier rejections. With
  //! `after_release`, nothing is selected before the operator has let go once (force zero): after a
  //! target is reached, the small forces of settling there are not the start of a new motion.
  void restart(const Vec3& x_c, bool after_release = false) noexcept;
  //! Starts a new decision after the operator opposed the selected target: that target stays out of
  //! this decision, so the robot does not pull toward it again while the operator corrects.
  void reject_selected(const Vec3& x_c) noexcept;
  //! Selects candidate `index` explicitly; returns false if out of range.
  bool select(int index) noexcept;

  [[nodiscard]] int selected() const noexcept { return selected_; }
  //! False while a restart waits for the operator to let go.
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  [[nodiscard]] const Vec3& decision_start() const noexcept { return decision_start_; }
  [[nodiscard]] std::span<const CandidateState> candidates() const noexcept { return candidates_; }
  [[nodiscard]] const TargetConfig& config() const noexcept { return config_; }

 private:
  TargetConfig config_;
  std::vector<CandidateState> candidates_;
  std::vector<Vec3> positions_;  //!< the candidates' positions, contiguous for the batched features
  // Per-cycle scratch of max_candidates entries: all candidates are classified in one batched pass.
  std::vector<Features> features_;
  std::vector<double> inputs_;
  std::vector<double> raw_;  //!< kMaxClasses posteriors per candidate
  Vec3 decision_start_{Vec3::Zero()};
  int selected_ = -1;
  bool armed_ = true;
  int unique_candidate_ = -1;
  double unique_time_ = 0.0;
};

}  // namespace sharc
