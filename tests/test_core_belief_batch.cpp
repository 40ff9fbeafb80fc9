// The target belief computed for all candidates at once (vector lanes, a batched softmax) against the
// formula written out per candidate with std::log and std::exp, for set sizes that fill and split the
// vectors, over cycles in which the evidence accumulates and the operator's motion grows.
#include "rule_model.hpp"

#include <sharc/targets.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace sharc;

namespace {

struct Reference {
  std::vector<double> evidence, belief;
  Vec3 displacement = Vec3::Zero();
  double path = 0.0;
};

// One cycle of the belief (sharc/targets.hpp), candidate by candidate, from the set's own posteriors.
void reference_cycle(const CandidateSet& set, const TargetConfig& cfg, const IntentionEstimator& intention,
                     double dt, const Vec3& v_operator, Reference& r) {
  r.displacement += v_operator * dt;
  r.path += v_operator.norm() * dt;
  const Vec3 reached = set.decision_start() + r.displacement;
  const double keep = cfg.belief_memory_time / (cfg.belief_memory_time + dt);
  std::vector<double> score(set.size());
  for (std::size_t i = 0; i < set.size(); ++i) {
    const ClassificationState& c = set[i].classification;
    double q = 0.0;
    for (std::size_t k = 0; k < intention.num_classes(); ++k) {
      const Behaviour b = intention.behaviour_of(k);
      q += (b == Behaviour::Coinciding ? 1.0 : b == Behaviour::Opposite ? 0.0 : 0.5) * c.posteriors[k];
    }
    q = std::clamp(q, 0.0, 1.0);
    r.evidence[i] = keep * r.evidence[i] + dt / cfg.belief_evidence_time * std::log((0.05 + q) / (1.05 - q));
    const double direct = (set[i].position - set.decision_start()).norm();
    const double detour = r.path + (set[i].position - reached).norm() - direct;
    score[i] = r.evidence[i] - std::max(0.0, detour) / cfg.belief_motion_scale;
  }
  const double top = *std::max_element(score.begin(), score.end());
  double sum = 0.0;
  for (double& s : score) sum += s = std::exp(s - top);
  for (std::size_t i = 0; i < set.size(); ++i) r.belief[i] = score[i] / sum;
}

}  // namespace

TEST(TargetBelief, AllCandidatesAtOnceMatchTheFormulaPerCandidate) {
  for (int width : {2, 4, 8}) {
    for (std::size_t n : {1u, 2u, 3u, 5u, 8u, 13u, 16u, 32u}) {
      TargetConfig cfg;
      cfg.candidates.clear();
      IntentionConfig icfg;
      icfg.simd_width = width;
      const IntentionEstimator intention(icfg, test::rule_model());
      CandidateSet set(cfg, intention);
      std::vector<Vec3> positions;
      for (std::size_t i = 0; i < n; ++i) {
        const double a = 6.283185307179586 * static_cast<double>(i) / static_cast<double>(n);
        positions.emplace_back(0.3 * std::cos(a), 0.3 * std::sin(a), 0.05 * static_cast<double>(i % 3));
      }
      ASSERT_TRUE(set.assign(positions, Vec3::Zero()));
      Reference r{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
      const double dt = 0.001;
      Vec3 x_c = Vec3::Zero();
      for (int step = 0; step < 300; ++step) {
        // A push that turns slowly, so that every candidate is approached or opposed in turn.
        const double heading = 0.01 * step;
        const Vec3 force(8.0 * std::cos(heading), 8.0 * std::sin(heading), 1.0);
        const Vec3 v_operator = force / 255.0;
        set.classify(dt, x_c, force, v_operator, /*deciding=*/true, intention);
        reference_cycle(set, cfg, intention, dt, v_operator, r);
        x_c += v_operator * dt;
        std::size_t best = 0;
        for (std::size_t i = 0; i < n; ++i) {
          ASSERT_NEAR(set[i].belief, r.belief[i], 1e-12) << "width " << width << ", " << n << " candidates, step "
                                                          << step << ", candidate " << i;
          if (set[i].belief > set[best].belief) best = i;
        }
        ASSERT_EQ(set.most_believed(), static_cast<int>(best));
      }
    }
  }
}

TEST(TargetBelief, ARestartForgetsTheEvidenceOfEveryCandidate) {
  TargetConfig cfg;
  cfg.candidates.clear();
  const IntentionEstimator intention(IntentionConfig{}, test::rule_model());
  CandidateSet set(cfg, intention);
  const std::vector<Vec3> positions{Vec3(0.3, 0, 0), Vec3(-0.3, 0, 0), Vec3(0, 0.3, 0), Vec3(0, -0.3, 0),
                                    Vec3(0.2, 0.2, 0)};
  ASSERT_TRUE(set.assign(positions, Vec3::Zero()));
  // A push toward the third candidate: it becomes the most believed.
  for (int step = 0; step < 200; ++step)
    set.classify(0.001, Vec3::Zero(), Vec3(0, 10, 0), Vec3(0, 10, 0) / 255.0, true, intention);
  ASSERT_EQ(set.most_believed(), 2);
  ASSERT_GT(set[2].belief, 0.25);  // above the uniform 0.2
  ASSERT_LT(set[3].belief, 0.1);   // the opposite one
  set.restart(Vec3::Zero());
  for (std::size_t i = 0; i < set.size(); ++i) EXPECT_DOUBLE_EQ(set[i].belief, 0.2);
  EXPECT_EQ(set.most_believed(), 0);  // the first of equals
  // With no force (nothing to infer) the first cycle after the restart is uniform again.
  set.classify(0.001, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), true, intention);
  for (std::size_t i = 0; i < set.size(); ++i) EXPECT_NEAR(set[i].belief, 0.2, 1e-15);
}
