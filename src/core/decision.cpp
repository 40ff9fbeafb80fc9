#include "sharc/decision.hpp"

#include "sharc/config_error.hpp"
#include "sharc/features.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

void SharedConfig::validate() const {
  validate_parameters(*this, "shared");
  if (!(yield_onset < yield_full)) throw ConfigError("shared.yield_onset", "must be below shared.yield_full");
}

namespace {
// Smooth step from 1 (at or below `onset`) to 0 (at or above `full`), C1 at both ends.
double fade(double x, double onset, double full) noexcept {
  const double u = std::clamp((x - onset) / (full - onset), 0.0, 1.0);
  return 1.0 - u * u * (3.0 - 2.0 * u);
}
}  // namespace

DecisionLayer::DecisionLayer(const TargetConfig& targets, const SharedConfig& shared,
                             const IntentionEstimator& intention)
    : targets_config_(&targets),
      shared_config_(&shared),
      thresholds_{targets.decision_time, targets.belief_select, targets.belief_switch, targets.belief_release},
      candidates_(targets, intention),
      workspace_(intention.workspace()),
      shared_enabled_(shared.enabled) {}

void DecisionLayer::transition(DecisionEvent event, const Vec3& x_c, int index) noexcept {
  switch (event) {
    case DecisionEvent::Cleared:
      restart(x_c, /*armed=*/true);
      phase_ = DecisionPhase::Deciding;
      return;
    case DecisionEvent::Selected:
    case DecisionEvent::Switched:
      // A switch is counted as such, not as another selection.
      ++(event == DecisionEvent::Selected ? counters_.targets_selected : counters_.target_switches);
      forget_execution();
      executed_mode_ = Mode::Active;  // nothing classified yet: Alg. 1, line 13
      unconfirmed_time_ = 0.0;
      candidates_.mark_selected(index);
      executed_path_ = Segment{x_c, candidates_[static_cast<std::size_t>(index)].position};
      phase_ = DecisionPhase::Executing;
      return;
    case DecisionEvent::Released:
      ++counters_.targets_released;
      forget_execution();
      phase_ = DecisionPhase::Deciding;
      return;
    case DecisionEvent::Reached:
      // The robot settles onto the target until pushed, and nothing is selected before the operator
      // has let go once: the small forces of settling are not the start of a new motion.
      ++counters_.targets_reached;
      reached_ = candidates_.selected();
      settle_target_ = candidates_[static_cast<std::size_t>(reached_)].position;
      restart(x_c, /*armed=*/false);
      phase_ = DecisionPhase::Settling;
      return;
    case DecisionEvent::Opposed:
      ++counters_.decision_restarts;
      restart(x_c, /*armed=*/true);
      phase_ = DecisionPhase::PassiveAfterRestart;
      return;
    case DecisionEvent::Overridden:
      ++counters_.overrides;
      restart(x_c, /*armed=*/true);
      phase_ = DecisionPhase::Deciding;
      return;
    case DecisionEvent::Pushed:
      phase_ = DecisionPhase::Deciding;
      return;
  }
}

void DecisionLayer::forget_execution() noexcept {
  candidates_.mark_selected(-1);
  executed_ = ClassificationState{};
  unique_candidate_ = -1;
  unique_time_ = 0.0;
  opposite_time_ = 0.0;
  override_time_ = 0.0;
}

void DecisionLayer::restart(const Vec3& x_c, bool armed) noexcept {
  candidates_.restart(x_c);
  forget_execution();
  executed_path_ = Segment{x_c, x_c};
  armed_ = armed;
}

void DecisionLayer::reset(const Vec3& x_c) noexcept {
  counters_ = DecisionCounters{};
  push_time_ = 0.0;
  transition(DecisionEvent::Cleared, x_c);
  mode_ = Mode::Idle;
  x_target_ = x_c;
  guidance_ = 1.0;
}

bool DecisionLayer::set_candidates(std::span<const Vec3> positions, const Vec3& x_c) noexcept {
  if (!candidates_.assign(positions, x_c)) return false;
  transition(DecisionEvent::Cleared, x_c);
  return true;
}

bool DecisionLayer::select(int index, const Vec3& x_c) noexcept {
  if (index < 0 || static_cast<std::size_t>(index) >= candidates_.size()) return false;
  transition(DecisionEvent::Selected, x_c, index);
  return true;
}

void DecisionLayer::clear(const Vec3& x_c) noexcept { transition(DecisionEvent::Cleared, x_c); }

void DecisionLayer::set_shared_enabled(bool enabled, const Vec3& x_c) noexcept {
  if (enabled == shared_enabled_) return;
  shared_enabled_ = enabled;
  clear(x_c);
}

void DecisionLayer::hold(const Vec3& x_c) noexcept {
  mode_ = Mode::Hold;
  x_target_ = x_c;
  reached_ = -1;
  guidance_ = 1.0;
}

int DecisionLayer::paper_rule(double dt, bool pushing) noexcept {
  // Sec. 6: the one selectable candidate that is Coinciding while no other is, for decision_time. A
  // force too small to carry a direction is no evidence: the classes it reads neither count nor reset.
  if (!pushing) return -1;
  int count = 0, index = -1;
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    const auto& c = candidates_[i];
    if (c.selectable && c.classification.behaviour == Behaviour::Coinciding) {
      ++count;
      index = static_cast<int>(i);
    }
  }
  if (count != 1) {
    unique_candidate_ = -1;
    unique_time_ = 0.0;
    return -1;
  }
  if (index != unique_candidate_) {
    unique_candidate_ = index;
    unique_time_ = 0.0;
  }
  unique_time_ += dt;
  const bool pushed = push_time_ + 1e-12 >= targets_config_->select_push_time;
  return pushed && unique_time_ + 1e-12 >= thresholds_.decision_time ? index : -1;
}

void DecisionLayer::belief_rule(const Vec3& x_c) noexcept {
  const int best = candidates_.most_believed();
  if (best < 0) return;
  const auto& top = candidates_[static_cast<std::size_t>(best)];
  const int selected = candidates_.selected();
  // The belief weighs the candidates against each other; only the classifier says whether the operator
  // heads for the winner now. Without that, a lone candidate (belief 1) would be chosen by any push.
  const bool pushed_toward_top = push_time_ + 1e-12 >= targets_config_->select_push_time &&
                                 top.classification.behaviour == Behaviour::Coinciding;
  if (selected < 0) {
    if (armed_ && pushed_toward_top && top.selectable && top.belief >= thresholds_.belief_select)
      transition(DecisionEvent::Selected, x_c, best);
    return;
  }
  // The evidence turned: another candidate is now the operator's likely goal, or none is the selected one.
  if (best != selected && pushed_toward_top && top.selectable && top.belief >= thresholds_.belief_switch) {
    transition(DecisionEvent::Switched, x_c, best);
  } else if (candidates_[static_cast<std::size_t>(selected)].belief < thresholds_.belief_release) {
    transition(DecisionEvent::Released, x_c);
  }
}

namespace {
Mode algorithm_one_mode(Behaviour executed) noexcept {
  switch (executed) {
    case Behaviour::Opposite: return Mode::Passive;             // Alg. 1, lines 3-5
    case Behaviour::CoincidingDeviation: return Mode::Guiding;  // Alg. 1, lines 10-11
    default: return Mode::Active;                               // Alg. 1, line 13; Accompany carries on
  }
}
}  // namespace

void DecisionLayer::confirm_executed_mode(double dt) noexcept {
  // A class that flickers for a few cycles (a deviation at the edge of the path, a brief Opposite) is
  // not a change of intention; a persistent Opposite restarts the decision on its own (decision_time).
  const Mode wanted = algorithm_one_mode(executed_.behaviour);
  if (phase_ != DecisionPhase::Executing || wanted == executed_mode_) {
    unconfirmed_time_ = 0.0;
    return;
  }
  unconfirmed_time_ += dt;
  if (unconfirmed_time_ + 1e-12 < shared_config_->mode_confirm_time) return;
  executed_mode_ = wanted;
  unconfirmed_time_ = 0.0;
}

Mode DecisionLayer::choose_mode() const noexcept {
  if (!shared_enabled_) return Mode::Passive;
  switch (phase_) {
    case DecisionPhase::Executing: return executed_mode_;
    case DecisionPhase::PassiveAfterRestart: return Mode::Passive;  // Alg. 1, lines 3-5, until a new target
    default: return Mode::Idle;                                     // Deciding, Settling: no target
  }
}

void DecisionLayer::follow_executed_path(const DecisionInput& in, const IntentionEstimator& intention) noexcept {
  if (phase_ != DecisionPhase::Executing) return;
  const Vec3& target = candidates_[static_cast<std::size_t>(candidates_.selected())].position;
  if ((in.x_c - target).norm() < targets_config_->reach_tolerance) {
    transition(DecisionEvent::Reached, in.x_c);
  } else {
    intention.classify(in.dt, compute_features(in.force_base, in.x_c, executed_path_), executed_, workspace_, in.rich,
                       executed_path_.end - executed_path_.start);
  }
}

void DecisionLayer::watch_opposite(const DecisionInput& in, bool predicting) noexcept {
  // Sec. 6: a persistent Opposite while executing means the operator changed target: decide again,
  // over all candidates (the opposed one included, as in the paper); passive meanwhile (Alg. 1).
  // The Opposite counts once it is the executed path's mode (Passive, after mode_confirm_time).
  if (phase_ == DecisionPhase::Executing && executed_.behaviour == Behaviour::Opposite &&
      executed_mode_ == Mode::Passive && shared_config_->restart_on_opposite && predicting) {
    opposite_time_ += in.dt;
    if (opposite_time_ + 1e-12 >= thresholds_.decision_time) transition(DecisionEvent::Opposed, in.x_c);
  } else {
    opposite_time_ = 0.0;
  }
}

void DecisionLayer::place_target(Mode mode, const DecisionInput& in) noexcept {
  const Vec3& x_c = in.x_c;
  switch (mode) {
    case Mode::Active:  // Alg. 1, line 13: X_t = X_wp
      x_target_ = candidates_[static_cast<std::size_t>(candidates_.selected())].position;
      break;
    case Mode::Guiding:  // Alg. 1, line 11: X_cp, midpoint of the target and C_p, refreshed every cycle
      x_target_ = 0.5 * (candidates_[static_cast<std::size_t>(candidates_.selected())].position +
                         closest_point(executed_path_, x_c).point);
      break;
    default:  // no target: X_t = X_c (Sec. 3), or the target just reached while settling
      if (phase_ == DecisionPhase::Settling && (mode != Mode::Idle || in.force_base.squaredNorm() > 0.0))
        transition(DecisionEvent::Pushed, x_c);
      x_target_ = phase_ == DecisionPhase::Settling ? settle_target_ : x_c;
      break;
  }
}

bool DecisionLayer::yield_guidance(Mode mode, const DecisionInput& in, bool predicting) noexcept {
  // The part of the force that does not go the robot's way fades the pull toward X_t (X_t moves toward
  // X_c), so the two never settle into a tug of war. A yield that persists for override_time makes the
  // selection the operator's to drop: the decision restarts.
  guidance_ = 1.0;
  if (mode != Mode::Active && mode != Mode::Guiding) {
    override_time_ = 0.0;
    return false;
  }
  const Vec3& x_c = in.x_c;
  const Vec3 pull = x_target_ - x_c;
  const double pull_norm = pull.norm();
  const Vec3 along = pull_norm > 1e-9 ? Vec3(pull / pull_norm) : Vec3::Zero();
  const double with = std::max(0.0, in.force_base.dot(along));
  const double against = (in.force_base - with * along).norm();
  guidance_ = fade(against, shared_config_->yield_onset, shared_config_->yield_full);
  x_target_ = x_c + guidance_ * pull;
  // The operator's disagreement, integrated: it grows while the force off the robot's way is past
  // the onset (the guidance is yielding) and drains at the same rate otherwise, so a brief swerve
  // does not count and a tug of war at any force past the onset ends within override_time.
  override_time_ = std::max(0.0, override_time_ + (against > shared_config_->yield_onset ? in.dt : -in.dt));
  if (!(override_time_ + 1e-12 >= shared_config_->override_time && predicting)) return false;
  transition(DecisionEvent::Overridden, x_c);
  x_target_ = x_c;
  return true;
}

void DecisionLayer::update(const DecisionInput& in, const IntentionEstimator& intention) noexcept {
  reached_ = -1;
  // 1. The path under execution (Alg. 1, line 2).
  follow_executed_path(in, intention);
  if (in.force_base.squaredNorm() == 0.0) armed_ = true;
  const double evidence_force = targets_config_->evidence_force;
  const bool pushing = in.force_base.squaredNorm() >= evidence_force * evidence_force;
  push_time_ = pushing ? push_time_ + in.dt : 0.0;

  // 2. Every candidate's virtual path and the belief (Sec. 6), then the selection rule; a persistent
  //    Opposite restarts the decision.
  candidates_.classify(in.dt, in.x_c, in.force_base, in.operator_velocity, phase_ != DecisionPhase::Executing,
                       intention, in.rich);
  const bool predicting = shared_enabled_ && targets_config_->predict && intention.has_model();
  if (predicting) {
    if (targets_config_->prediction == PredictionRule::Belief) {
      belief_rule(in.x_c);
    } else if (phase_ != DecisionPhase::Executing && armed_) {
      const int chosen = paper_rule(in.dt, pushing);
      if (chosen >= 0) transition(DecisionEvent::Selected, in.x_c, chosen);
    }
  }
  confirm_executed_mode(in.dt);
  watch_opposite(in, predicting);

  // 3. Algorithm 1: mode and X_t; the guidance yields to the operator.
  Mode mode = choose_mode();
  place_target(mode, in);
  if (yield_guidance(mode, in, predicting)) mode = choose_mode();
  // An empty energy tank: the autonomy fades to passive (the controller's Eq. 7 blend starts on the
  // switch). X_t stays Algorithm 1's, so the autonomy resumes where it would be.
  mode_ = in.tank_depleted ? Mode::Passive : mode;
}

int DecisionLayer::reported_candidate(const IntentionEstimator& intention) const noexcept {
  if (candidates_.selected() >= 0) return candidates_.selected();
  if (candidates_.empty()) return -1;
  if (targets_config_->prediction == PredictionRule::Belief) return candidates_.most_believed();
  // While deciding by the paper's rule, the candidate most believed Coinciding.
  const int k = intention.class_of(Behaviour::Coinciding);
  std::size_t best = 0;
  if (k >= 0) {
    for (std::size_t i = 1; i < candidates_.size(); ++i)
      if (candidates_[i].classification.posteriors[static_cast<std::size_t>(k)] >
          candidates_[best].classification.posteriors[static_cast<std::size_t>(k)])
        best = i;
  }
  return static_cast<int>(best);
}

}  // namespace sharc
