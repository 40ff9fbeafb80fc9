#include "sharc/targets.hpp"

#include "sharc/config_error.hpp"
#include "sharc/vector_math.hpp"
#include "simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace sharc {

namespace {

using namespace simd;

// ln(x) for positive, finite, normal x, one per lane, to about 1 ulp: x = m 2^e with m in
// [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^17.
// The exponent e becomes a double through the bits of 2^52 + (e + 1023), which is exact.
template <int W>
[[gnu::always_inline]] inline Vd<W> log_positive(Vd<W> x) noexcept {
  constexpr std::uint64_t kMantissa = 0x000fffffffffffffULL, kOne = 0x3ff0000000000000ULL;
  constexpr std::uint64_t kTwo52 = 0x4330000000000000ULL;  // 2^52: its mantissa holds an integer below it
  const Vu<W> bits = __builtin_bit_cast(Vu<W>, x);
  const Vd<W> biased = __builtin_bit_cast(Vd<W>, ((bits >> 52) & 0x7ff) | kTwo52) - 0x1p52;
  Vd<W> m = __builtin_bit_cast(Vd<W>, (bits & kMantissa) | kOne);
  const Vu<W> high = m > 1.4142135623730951;
  m = high ? m * 0.5 : m;
  const Vd<W> e = (high ? biased + 1.0 : biased) - 1023.0;
  const Vd<W> s = (m - 1.0) / (m + 1.0), s2 = s * s;
  const Vd<W> series =
      1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 + s2 * (1.0 / 13 + s2 * (1.0 / 15 + s2 / 17)))))));
  return e * 0.6931471805599453 + 2.0 * s * series;
}

using detail::BeliefLanes;

struct BeliefStep {
  const double* toward;  //!< per class: P(heading for the candidate)
  std::size_t classes;   //!< 0 without a model: every q is 1/2
  double keep, rate;     //!< evidence kept and added per cycle
  Vec3 reached;          //!< decision start + the operator's displacement [m]
  double path;           //!< the operator's path length [m]
  double scale;          //!< targets.belief_motion_scale [m]
};

// The evidence and score of candidates [0, n) of `lanes`, W at a time (update_belief() says what
// they are). No fused multiply-add anywhere: every lane rounds as the scalar expressions would.
template <int W>
[[gnu::always_inline]] inline void belief_scores(const BeliefStep& step, std::size_t n, BeliefLanes& lanes) noexcept {
  constexpr double kFloor = 0.05;  // no single reading is proof
  for (std::size_t i = 0; i < n; i += W) {
    Vd<W> q = splat<W>(0.0);
    for (std::size_t k = 0; k < step.classes; ++k) q = q + step.toward[k] * load<W>(lanes.posteriors[k].data() + i);
    q = load<W>(lanes.primed.data() + i) > 0.0 ? q : splat<W>(0.5);
    q = clamp<W>(q, 0.0, 1.0);  // posteriors sum to 1 up to rounding
    const Vd<W> odds = (kFloor + q) / (kFloor + 1.0 - q);
    const Vd<W> evidence = step.keep * load<W>(lanes.evidence.data() + i) + step.rate * log_positive<W>(odds);
    store<W>(lanes.evidence.data() + i, evidence);
    const Vd<W> dx = load<W>(lanes.x.data() + i) - step.reached.x();
    const Vd<W> dy = load<W>(lanes.y.data() + i) - step.reached.y();
    const Vd<W> dz = load<W>(lanes.z.data() + i) - step.reached.z();
    const Vd<W> remaining = simd::sqrt<W>((dx * dx + dy * dy) + dz * dz);
    const Vd<W> detour = (step.path + remaining) - load<W>(lanes.direct.data() + i);
    store<W>(lanes.score.data() + i, evidence - (0.0 < detour ? detour : splat<W>(0.0)) / step.scale);
  }
}

using BeliefFn = void (*)(const BeliefStep&, std::size_t, BeliefLanes&) noexcept;
void belief_w2(const BeliefStep& step, std::size_t n, BeliefLanes& lanes) noexcept { belief_scores<2>(step, n, lanes); }
#ifdef SHARC_SIMD_X86_KERNELS
// This file is compiled with -ffp-contract=off (CMakeLists.txt): no multiply and add is fused, in any
// of the kernels.
[[gnu::target("avx")]] void belief_w4(const BeliefStep& step, std::size_t n, BeliefLanes& lanes) noexcept {
  belief_scores<4>(step, n, lanes);
}
[[gnu::target("avx512f,avx512dq,avx512vl")]] void belief_w8(const BeliefStep& step, std::size_t n,
                                                            BeliefLanes& lanes) noexcept {
  belief_scores<8>(step, n, lanes);
}
#endif

BeliefFn belief_kernel(int requested) noexcept {
#ifdef SHARC_SIMD_X86_KERNELS
  const int width = choose_width(requested);
  if (width >= 8) return belief_w8;
  if (width >= 4) return belief_w4;
#endif
  (void)requested;
  return belief_w2;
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

std::string_view to_string(TargetSource s) noexcept {
  switch (s) {
    case TargetSource::Given: return "given";
    case TargetSource::Learned: return "learned";
    case TargetSource::Both: return "both";
  }
  return "unknown";
}

bool target_source_from_string(std::string_view name, TargetSource& out) noexcept {
  for (auto s : {TargetSource::Given, TargetSource::Learned, TargetSource::Both}) {
    if (to_string(s) == name) {
      out = s;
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
  if (learned.size() > kMaxCandidates)
    throw ConfigError("targets.learned", "has " + std::to_string(learned.size()) + " entries; at most " +
                                             std::to_string(kMaxCandidates) + " are supported");
  for (std::size_t k = 0; k < learned.size(); ++k) {
    const std::string at = "targets.learned[" + std::to_string(k) + "]";
    for (int i = 0; i < 3; ++i)
      if (!(std::isfinite(learned[k].position[i]) && std::abs(learned[k].position[i]) <= kMaxCandidateCoordinate))
        throw ConfigError(at + ".position[" + std::to_string(i) + "]",
                          "must be in [-1000, 1000] [m]");
    if (learned[k].visits < 1) throw ConfigError(at + ".visits", "must be >= 1");
    if (!(std::isfinite(learned[k].idle) && learned[k].idle >= 0.0))
      throw ConfigError(at + ".idle", "must be >= 0 [s]");
  }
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
  if (intention.layout() == InputLayout::Rich) rich_inputs_.resize(kNumRichInputs * kMaxCandidates);
  (void)assign(config_->candidates, Vec3::Zero());
}

bool CandidateSet::assign(std::span<const Vec3> positions, const Vec3& x_c) noexcept {
  if (positions.size() > kMaxCandidates) return false;
  for (const auto& p : positions)
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCandidateCoordinate) return false;
  count_ = positions.size();
  for (std::size_t i = 0; i < count_; ++i) {
    positions_[i] = positions[i];
    belief_.x[i] = positions[i].x();
    belief_.y[i] = positions[i].y();
    belief_.z[i] = positions[i].z();
    candidates_[i] = CandidateState{positions[i]};
  }
  restart(x_c);
  return true;
}

void CandidateSet::start_decision_at(const Vec3& x_c) noexcept {
  decision_start_ = x_c;
  operator_displacement_.setZero();
  operator_path_ = 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    candidates_[i].virtual_path = Segment{x_c, candidates_[i].position};
    belief_.direct[i] = (positions_[i] - x_c).norm();
  }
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
  }
  most_believed_ = count_ > 0 ? 0 : -1;
  belief_.evidence.fill(0.0);  // the padding too: the kernel computes on it
}

void CandidateSet::mark_selected(int index) noexcept {
  selected_ = index;
  for (std::size_t i = 0; i < count_; ++i) candidates_[i].selected = static_cast<int>(i) == index;
}

void CandidateSet::classify(double dt, const Vec3& x_c, const Vec3& force_base, const Vec3& operator_velocity,
                            bool deciding, const IntentionEstimator& intention, const RichCycle& rich) noexcept {
  // Fig. 4(a): while the operator does not push, there is nothing to infer; the virtual trajectories
  // start wherever the robot is when the operator begins.
  if (deciding && force_base.squaredNorm() == 0.0 && (decision_start_ - x_c).squaredNorm() > 0.0)
    start_decision_at(x_c);
  operator_displacement_ += operator_velocity * dt;
  operator_path_ += operator_velocity.norm() * dt;

  const std::size_t n = count_;
  const double min_length2 = config_->min_path_length * config_->min_path_length;
  for (std::size_t i = 0; i < n; ++i) {
    auto& c = candidates_[i];  // its virtual path starts at the decision start (start_decision_at())
    c.selectable = (c.position - decision_start_).squaredNorm() >= min_length2;
  }
  // Every virtual path starts at the decision start: features and classes of all of them at once.
  compute_features_batch(force_base, x_c, decision_start_, {positions_.data(), n}, {features_.data(), n},
                         simd_width_);
  std::array<ClassificationState*, kMaxCandidates> states;
  for (std::size_t i = 0; i < n; ++i) states[i] = &candidates_[i].classification;
  // The buffer was sized for the estimator the set was built with; another's wider inputs do not fit.
  if (rich_inputs_.empty() && intention.num_inputs() > kNumMemoryInputs) return;
  double* const inputs = rich_inputs_.empty() ? inputs_.data() : rich_inputs_.data();
  intention.prepare_inputs(dt, n, features_.data(), states.data(), inputs, rich, &decision_start_, positions_.data());
  intention.raw_posteriors(n, inputs, raw_.data(), workspace_);
  intention.update_states(dt, n, features_.data(), raw_.data(), states.data());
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
  // Evidence from the motion so far (Bayesian goal inference after Dragan & Srinivasa, 2013): the motion
  // the operator induced is likelier the less of a detour it is on the way to the candidate,
  // P(motion | goal) ~ exp(-(path so far + remaining distance - direct distance) / scale). It is the
  // operator's own motion (F / D), not the robot's, so the autonomy cannot confirm its own choice.
  // All candidates at once: their inputs gathered into lanes, one vector kernel, the softmax.
  const bool classified = intention.has_model();
  const BeliefStep step{.toward = toward_.data(),
                        .classes = classified ? intention.num_classes() : 0,
                        .keep = config_->belief_memory_time / (config_->belief_memory_time + dt),
                        .rate = dt / config_->belief_evidence_time,
                        .reached = decision_start_ + operator_displacement_,
                        .path = operator_path_,
                        .scale = config_->belief_motion_scale};
  BeliefLanes& lanes = belief_;
  for (std::size_t i = 0; i < n; ++i) {
    const ClassificationState& c = candidates_[i].classification;
    for (std::size_t k = 0; k < step.classes; ++k) lanes.posteriors[k][i] = c.posteriors[k];
    lanes.primed[i] = c.primed && classified ? 1.0 : 0.0;
  }
  static const BeliefFn widest = belief_kernel(0);
  (simd_width_ == 0 ? widest : belief_kernel(simd_width_))(step, n, lanes);
  // Softmax, shifted by the largest score; scores more than 700 below it give 0.
  double* score = lanes.score.data();
  double top = -1e300;
  for (std::size_t i = 0; i < n; ++i) top = std::max(top, score[i]);
  for (std::size_t i = 0; i < n; ++i) score[i] = std::max(score[i] - top, -700.0);
  exp_in_place(score, n, simd_width_);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += score[i];
  std::size_t best = 0;  // the first of equals
  double best_belief = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double belief = score[i] / sum;
    candidates_[i].belief = belief;
    if (i == 0 || belief > best_belief) {
      best = i;
      best_belief = belief;
    }
  }
  most_believed_ = static_cast<int>(best);
}

}  // namespace sharc
