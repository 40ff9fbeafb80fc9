#include "sharc/targets.hpp"

#include "sharc/config_error.hpp"

#include <array>
#include <cmath>

namespace sharc {

namespace {
// A candidate farther than this is a corrupt message, not a target [m].
constexpr double kMaxCoordinate = 1000.0;
}  // namespace

void TargetConfig::validate() const {
  if (max_candidates < 1 || max_candidates > 1024)
    throw ConfigError("targets.max_candidates", "must be in [1, 1024]");
  if (candidates.size() > max_candidates)
    throw ConfigError("targets.candidates", "has " + std::to_string(candidates.size()) +
                                                " entries, more than targets.max_candidates = " +
                                                std::to_string(max_candidates));
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (!candidates[i].allFinite() || candidates[i].cwiseAbs().maxCoeff() > kMaxCoordinate)
      throw ConfigError("targets.candidates[" + std::to_string(i) + "]", "must be finite and within 1 km [m]");
  if (!(std::isfinite(decision_time) && decision_time >= 0.0))
    throw ConfigError("targets.decision_time", "must be >= 0 [s]");
  if (!(std::isfinite(reach_tolerance) && reach_tolerance > 0.0))
    throw ConfigError("targets.reach_tolerance", "must be > 0 [m]");
  if (!(std::isfinite(min_path_length) && min_path_length >= 0.0))
    throw ConfigError("targets.min_path_length", "must be >= 0 [m]");
}

TargetPredictor::TargetPredictor(const TargetConfig& config) : config_(config) {
  config_.validate();
  candidates_.reserve(config_.max_candidates);
  positions_.reserve(config_.max_candidates);
  positions_.assign(config_.candidates.begin(), config_.candidates.end());
  features_.resize(config_.max_candidates);
  inputs_.resize(kNumFeatures * config_.max_candidates);
  raw_.resize(kMaxClasses * config_.max_candidates);
  for (const auto& p : config_.candidates) candidates_.push_back(CandidateState{p});
  // The features kernel is chosen on its first call (CPUID, getenv): here, not in the first cycle.
  compute_features_batch(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), {}, {});
}

TargetPredictor::TargetPredictor(const TargetPredictor& other) : TargetPredictor(other.config_) { *this = other; }

TargetPredictor& TargetPredictor::operator=(const TargetPredictor& other) {
  if (this == &other) return *this;
  config_ = other.config_;
  // Vector assignment keeps (never shrinks) this object's capacity; reserve tops it up to the config.
  candidates_.reserve(config_.max_candidates);
  positions_.reserve(config_.max_candidates);
  candidates_ = other.candidates_;
  positions_ = other.positions_;
  features_ = other.features_;
  inputs_ = other.inputs_;
  raw_ = other.raw_;
  decision_start_ = other.decision_start_;
  selected_ = other.selected_;
  armed_ = other.armed_;
  unique_candidate_ = other.unique_candidate_;
  unique_time_ = other.unique_time_;
  return *this;
}

bool TargetPredictor::set_candidates(std::span<const Vec3> positions, const Vec3& x_c) noexcept {
  if (positions.size() > config_.max_candidates) return false;
  for (const auto& p : positions)
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinate) return false;
  candidates_.resize(positions.size());  // within the reserved capacity: no allocation
  positions_.assign(positions.begin(), positions.end());
  for (std::size_t i = 0; i < positions.size(); ++i) candidates_[i] = CandidateState{positions[i]};
  restart(x_c);
  return true;
}

void TargetPredictor::restart(const Vec3& x_c, bool after_release) noexcept {
  decision_start_ = x_c;
  armed_ = !after_release;
  selected_ = -1;
  unique_candidate_ = -1;
  unique_time_ = 0.0;
  for (auto& c : candidates_) {
    c.selected = false;
    c.rejected = false;
    c.classification.primed = false;  // a new decision forgets the old posteriors
  }
}

void TargetPredictor::reject_selected(const Vec3& x_c) noexcept {
  // Earlier rejections stand: the operator is still correcting toward a target not yet offered.
  std::array<bool, 1024> rejected{};
  for (std::size_t i = 0; i < candidates_.size(); ++i) rejected[i] = candidates_[i].rejected;
  if (selected_ >= 0) rejected[static_cast<std::size_t>(selected_)] = true;
  restart(x_c);
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    candidates_[i].rejected = rejected[i];
    candidates_[i].selectable = candidates_[i].selectable && !rejected[i];
  }
}

bool TargetPredictor::select(int index) noexcept {
  if (index < 0 || static_cast<std::size_t>(index) >= candidates_.size()) return false;
  for (auto& c : candidates_) c.selected = false;
  selected_ = index;
  candidates_[static_cast<std::size_t>(index)].selected = true;
  unique_candidate_ = -1;
  unique_time_ = 0.0;
  return true;
}

int TargetPredictor::update(double dt, const Vec3& x_c, const Vec3& force_base,
                            IntentionEstimator& intention, bool allow_selection) noexcept {
  const bool deciding = selected_ < 0;
  // Fig. 4(a): while the operator does not push, there is nothing to infer; the virtual trajectories
  // start wherever the robot is when the operator begins.
  if (deciding && force_base.squaredNorm() == 0.0) {
    decision_start_ = x_c;
    armed_ = true;
  }

  const std::size_t n = candidates_.size();
  for (std::size_t i = 0; i < n; ++i) {
    auto& c = candidates_[i];
    c.virtual_path = Segment{decision_start_, c.position};
    c.selectable = !c.rejected && (c.position - decision_start_).squaredNorm() >=
                                      config_.min_path_length * config_.min_path_length;
  }
  // Every virtual path starts at the decision start: features and classes of all of them at once.
  compute_features_batch(force_base, x_c, decision_start_, positions_, {features_.data(), n});
  intention.raw_posteriors({features_.data(), n}, inputs_, {raw_.data(), kMaxClasses * n});
  int coinciding_count = 0;
  int coinciding_index = -1;
  for (std::size_t i = 0; i < n; ++i) {
    auto& c = candidates_[i];
    intention.update_state(dt, features_[i], raw_.data() + kMaxClasses * i, c.classification);
    if (c.selectable && c.classification.behaviour == Behaviour::Coinciding) {
      ++coinciding_count;
      coinciding_index = static_cast<int>(i);
    }
  }
  if (!deciding || !config_.predict || !allow_selection || !armed_) {
    unique_candidate_ = -1;
    unique_time_ = 0.0;
    return -1;
  }
  if (coinciding_count != 1) {
    unique_candidate_ = -1;
    unique_time_ = 0.0;
    return -1;
  }
  if (coinciding_index != unique_candidate_) {
    unique_candidate_ = coinciding_index;
    unique_time_ = 0.0;
  }
  unique_time_ += dt;
  if (unique_time_ + 1e-12 < config_.decision_time) return -1;
  select(coinciding_index);
  return coinciding_index;
}

}  // namespace sharc
