#include "sharc/targets.hpp"

#include "sharc/config_error.hpp"
#include "sharc/vector_math.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace sharc {

namespace {
// ln(x) for a positive, finite, normal x, to about 1 ulp: x = m 2^e with m in [sqrt(1/2), sqrt(2)),
// ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^17. The belief takes
// one log per candidate per cycle; libm's was a tenth of the cycle.
double log_positive(double x) noexcept {
  // memcpy, not std::bit_cast: emscripten 3.1.6's libc++ (the browser build) has no bit_cast.
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  int e = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  bits = (bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;
  double m = 0.0;
  std::memcpy(&m, &bits, sizeof m);
  if (m > 1.4142135623730951) {
    m *= 0.5;
    ++e;
  }
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  const double series =
      1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 + s2 * (1.0 / 13 + s2 * (1.0 / 15 + s2 / 17)))))));
  return static_cast<double>(e) * 0.6931471805599453 + 2.0 * s * series;
}
}  // namespace

std::string_view to_string(PredictionRule r) noexcept {
  switch (r) {
    case PredictionRule::Paper: return "paper";
    case PredictionRule::Belief: return "belief";
  }
  return "unknown";
}

bool prediction_rule_from_string(std::string_view name, PredictionRule& out) noexcept {
  for (auto r : {PredictionRule::Paper, PredictionRule::Belief}) {
    if (to_string(r) == name) {
      out = r;
      return true;
    }
  }
  return false;
}

void TargetConfig::validate() const {
  validate_parameters(*this, "targets");
  if (candidates.size() > kMaxCandidates)
    throw ConfigError("targets.candidates", "has " + std::to_string(candidates.size()) + " entries; at most " +
                                                std::to_string(kMaxCandidates) + " are supported");
  if (!(belief_release < belief_select && belief_select <= belief_switch))
    throw ConfigError("targets.belief_select",
                      "needs targets.belief_release < targets.belief_select <= targets.belief_switch");
}

CandidateSet::CandidateSet(const TargetConfig& config, const IntentionEstimator& intention)
    : config_(&config), simd_width_(intention.config().simd_width), workspace_(intention.workspace()) {
  // The classifier's probability that the operator heads for a candidate, per class of its virtual
  // path: Coinciding toward it, Opposite away, Coinciding deviation (toward it, off the path) and
  // Accompany (no contact) no information either way.
  for (std::size_t k = 0; k < intention.num_classes(); ++k) {
    switch (intention.behaviour_of(k)) {
      case Behaviour::Coinciding: toward_[k] = 1.0; break;
      case Behaviour::Opposite: toward_[k] = 0.0; break;
      default: toward_[k] = 0.5; break;
    }
  }
  (void)assign(config_->candidates, Vec3::Zero());
}

bool CandidateSet::assign(std::span<const Vec3> positions, const Vec3& x_c) noexcept {
  if (positions.size() > kMaxCandidates) return false;
  for (const auto& p : positions)
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCandidateCoordinate) return false;
  count_ = positions.size();
  for (std::size_t i = 0; i < count_; ++i) {
    positions_[i] = positions[i];
    candidates_[i] = CandidateState{positions[i]};
  }
  restart(x_c);
  return true;
}

void CandidateSet::start_decision_at(const Vec3& x_c) noexcept {
  decision_start_ = x_c;
  operator_displacement_.setZero();
  operator_path_ = 0.0;
  for (std::size_t i = 0; i < count_; ++i) direct_[i] = (positions_[i] - x_c).norm();
}

void CandidateSet::restart(const Vec3& x_c) noexcept {
  start_decision_at(x_c);
  selected_ = -1;
  const double uniform = count_ > 0 ? 1.0 / static_cast<double>(count_) : 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    auto& c = candidates_[i];
    c.selected = false;
    c.classification.primed = false;  // a new decision forgets the old posteriors
    c.belief = uniform;
    c.virtual_path = Segment{x_c, c.position};
    evidence_[i] = 0.0;
  }
}

void CandidateSet::mark_selected(int index) noexcept {
  selected_ = index;
  for (std::size_t i = 0; i < count_; ++i) candidates_[i].selected = static_cast<int>(i) == index;
}

int CandidateSet::most_believed() const noexcept {
  int best = count_ > 0 ? 0 : -1;
  for (std::size_t i = 1; i < count_; ++i)
    if (candidates_[i].belief > candidates_[static_cast<std::size_t>(best)].belief) best = static_cast<int>(i);
  return best;
}

void CandidateSet::classify(double dt, const Vec3& x_c, const Vec3& force_base, const Vec3& operator_velocity,
                            bool deciding, const IntentionEstimator& intention) noexcept {
  // Fig. 4(a): while the operator does not push, there is nothing to infer; the virtual trajectories
  // start wherever the robot is when the operator begins.
  if (deciding && force_base.squaredNorm() == 0.0 && (decision_start_ - x_c).squaredNorm() > 0.0)
    start_decision_at(x_c);
  operator_displacement_ += operator_velocity * dt;
  operator_path_ += operator_velocity.norm() * dt;

  const std::size_t n = count_;
  const double min_length2 = config_->min_path_length * config_->min_path_length;
  for (std::size_t i = 0; i < n; ++i) {
    auto& c = candidates_[i];
    c.virtual_path = Segment{decision_start_, c.position};
    c.selectable = (c.position - decision_start_).squaredNorm() >= min_length2;
  }
  // Every virtual path starts at the decision start: features and classes of all of them at once.
  compute_features_batch(force_base, x_c, decision_start_, {positions_.data(), n}, {features_.data(), n},
                         simd_width_);
  const std::size_t n_in = intention.num_inputs();
  for (std::size_t i = 0; i < n; ++i)
    intention.prepare_inputs(dt, features_[i], candidates_[i].classification, inputs_.data() + n_in * i);
  intention.raw_posteriors(n, inputs_.data(), raw_.data(), workspace_);
  for (std::size_t i = 0; i < n; ++i)
    intention.update_state(dt, features_[i], raw_.data() + kMaxClasses * i, candidates_[i].classification);
  // No evidence without a push: a hand that barely touches the handle says nothing of where it heads,
  // whatever a classifier reads into it.
  const bool informative = force_base.squaredNorm() >= config_->evidence_force * config_->evidence_force;
  if (config_->prediction == PredictionRule::Belief && informative) update_belief(dt, intention);
}

void CandidateSet::update_belief(double dt, const IntentionEstimator& intention) noexcept {
  const std::size_t n = count_;
  if (n == 0) return;
  // Evidence from the classifier: q, the probability that the operator heads for candidate i read from
  // its virtual path's posteriors (toward_). Its log-odds, floored so that no single reading is proof,
  // are integrated at one independent reading per belief_evidence_time and forgotten over
  // belief_memory_time: the operator may change goal.
  constexpr double kFloor = 0.05;
  const double keep = config_->belief_memory_time / (config_->belief_memory_time + dt);
  const double rate = dt / config_->belief_evidence_time;
  const std::size_t n_classes = intention.num_classes();
  const bool classified = intention.has_model();
  // Evidence from the motion so far (Bayesian goal inference after Dragan & Srinivasa, 2013): the motion
  // the operator induced is likelier the less of a detour it is on the way to the candidate,
  // P(motion | goal) ~ exp(-(path so far + remaining distance - direct distance) / scale). It is the
  // operator's own motion (F / D), not the robot's, so the autonomy cannot confirm its own choice.
  const Vec3 reached = decision_start_ + operator_displacement_;
  std::array<double, kMaxCandidates> score{};
  double top = -1e300;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = candidates_[i].classification;
    double q = 0.5;
    if (c.primed && classified) {
      q = 0.0;
      for (std::size_t k = 0; k < n_classes; ++k) q += toward_[k] * c.posteriors[k];
    }
    q = std::clamp(q, 0.0, 1.0);  // posteriors sum to 1 up to rounding
    evidence_[i] = keep * evidence_[i] + rate * log_positive((kFloor + q) / (kFloor + 1.0 - q));
    const double detour = operator_path_ + (positions_[i] - reached).norm() - direct_[i];
    score[i] = evidence_[i] - std::max(0.0, detour) / config_->belief_motion_scale;
    top = std::max(top, score[i]);
  }
  // Softmax, shifted by the largest score; scores more than 700 below it give 0.
  for (std::size_t i = 0; i < n; ++i) score[i] = std::max(score[i] - top, -700.0);
  exp_in_place(score.data(), n, simd_width_);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += score[i];
  for (std::size_t i = 0; i < n; ++i) candidates_[i].belief = score[i] / sum;
}

}  // namespace sharc
