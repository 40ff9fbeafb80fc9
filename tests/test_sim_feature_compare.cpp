// The class-by-class feature comparison of `sharc generate --compare-features`: halves of class blocks,
// the two-sample KS statistic and quantiles checked against hand-computed values.
#include "sim/feature_compare.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace sharc;
using namespace sharc::sim;

namespace {
LabelledRow row(double force, double angle, double distance, const char* label, double t = -1.0) {
  return LabelledRow{Features{.force_norm = force, .angle = angle, .distance = distance}, label, t, -1};
}
}  // namespace

TEST(FeatureCompare, KsStatisticByHand) {
  EXPECT_DOUBLE_EQ(ks_statistic({1, 2, 3}, {1, 2, 3}), 0.0);
  EXPECT_DOUBLE_EQ(ks_statistic({1, 2}, {3, 4}), 1.0);
  // F_a jumps at 1, 2, 3, 4 by 1/4; F_b at 2.5 by 1: sup |F_a - F_b| = 0.5 just below 2.5.
  EXPECT_DOUBLE_EQ(ks_statistic({1, 2, 3, 4}, {2.5}), 0.5);
  // Ties count in both CDFs at once: at 1, F_a = 1/2, F_b = 1/3; at 2, both 1 and 2/3; at 3, both 1.
  EXPECT_NEAR(ks_statistic({1, 1}, {1, 2, 3}), 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(ks_statistic({}, {1.0}), 0.0);
  // Symmetric.
  EXPECT_DOUBLE_EQ(ks_statistic({0.1, 0.7, 0.3}, {0.2, 0.9}), ks_statistic({0.2, 0.9}, {0.1, 0.7, 0.3}));
}

TEST(FeatureCompare, QuantilesInterpolateBetweenOrderStatistics) {
  const std::vector<double> s{0.0, 10.0, 20.0, 30.0, 40.0};
  EXPECT_DOUBLE_EQ(quantile_sorted(s, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(quantile_sorted(s, 0.5), 20.0);
  EXPECT_DOUBLE_EQ(quantile_sorted(s, 0.1), 4.0);
  EXPECT_DOUBLE_EQ(quantile_sorted(s, 1.0), 40.0);
  EXPECT_TRUE(std::isnan(quantile_sorted({}, 0.5)));
}

TEST(FeatureCompare, HalvesCutEachClassBlockAtItsMiddle) {
  std::vector<LabelledRow> rows;
  for (int i = 0; i < 4; ++i) rows.push_back(row(i, 0, 0, "a"));
  for (int i = 0; i < 3; ++i) rows.push_back(row(i, 0, 0, "b"));
  EXPECT_EQ(class_half(rows, Half::First), (std::vector<std::size_t>{0, 1, 4}));
  EXPECT_EQ(class_half(rows, Half::Second), (std::vector<std::size_t>{2, 3, 5, 6}));
  EXPECT_EQ(class_half(rows, Half::All).size(), rows.size());
}

TEST(FeatureCompare, OnsetAndLowForceRunsFromConsecutiveRows) {
  // 100 Hz rows: 0.5 N twice, then 4, 8, 12 N (onset: from the last row below 3 N to the first at
  // >= 10 N, 3 rows = 0.03 s), 2 N once (a low-force run of 0.01 s), then 20 N.
  std::vector<LabelledRow> rows;
  for (double f : {0.5, 0.5, 4.0, 8.0, 12.0, 2.0, 20.0}) rows.push_back(row(f, 0, 0, "c"));
  std::vector<std::size_t> all(rows.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto onset = feature_samples(rows, all, "c", "onset", 0.01);
  ASSERT_EQ(onset.size(), 2u);
  EXPECT_NEAR(onset[0], 0.03, 1e-12);
  EXPECT_NEAR(onset[1], 0.01, 1e-12);
  const auto runs = feature_samples(rows, all, "c", "low_force_run", 0.01);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_NEAR(runs[0], 0.02, 1e-12);
  EXPECT_NEAR(runs[1], 0.01, 1e-12);
  // A gap in time cuts the run: the same rows with a jump before the 20 N row give no onset across it.
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].t = 0.01 * static_cast<double>(i) + (i >= 6 ? 1.0 : 0.0);
  EXPECT_EQ(feature_samples(rows, all, "c", "onset", 0.01).size(), 1u);
}

TEST(FeatureCompare, DistanceRatesFromConsecutiveRowsOfOneForceBand) {
  // 100 Hz rows (force, distance): a rest at 1 N drifting 1 mm per row, a push at 20 N swinging +2, -3 mm,
  // then 1 N again. Rates within a band only: the rows where the force crosses 3 N give none.
  std::vector<LabelledRow> rows;
  const double force[] = {1.0, 1.0, 1.0, 20.0, 20.0, 20.0, 1.0};
  const double distance[] = {0.010, 0.011, 0.012, 0.020, 0.022, 0.019, 0.030};
  for (int i = 0; i < 7; ++i) rows.push_back(row(force[i], 0.0, distance[i], "c"));
  std::vector<std::size_t> all(rows.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto low = feature_samples(rows, all, "c", "distance_rate_low_force", 0.01);
  ASSERT_EQ(low.size(), 2u);
  EXPECT_NEAR(low[0], 0.1, 1e-9);  // 1 mm in 10 ms
  EXPECT_NEAR(low[1], 0.1, 1e-9);
  const auto high = feature_samples(rows, all, "c", "distance_rate_high_force", 0.01);
  ASSERT_EQ(high.size(), 2u);
  EXPECT_NEAR(high[0], 0.2, 1e-9);
  EXPECT_NEAR(high[1], -0.3, 1e-9);
  // With times, the rate is over the rows' own interval: 12 ms between the push's first two rows.
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].t = 0.01 * static_cast<double>(i) + (i >= 4 ? 0.002 : 0.0);
  const auto timed = feature_samples(rows, all, "c", "distance_rate_high_force", 0.01);
  ASSERT_EQ(timed.size(), 2u);
  EXPECT_NEAR(timed[0], 0.002 / 0.012, 1e-9);
  EXPECT_NEAR(timed[1], -0.3, 1e-9);
  // A gap in time between the push's rows leaves only the rate before it.
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].t = 0.01 * static_cast<double>(i) + (i >= 5 ? 1.0 : 0.0);
  EXPECT_EQ(feature_samples(rows, all, "c", "distance_rate_high_force", 0.01).size(), 1u);
}

TEST(FeatureCompare, MeanKsKeepsTheDistanceRatesApart) {
  ClassComparison c;
  for (std::size_t k = 0; k < kComparedFeatures.size(); ++k) {
    FeatureComparison f;
    f.feature = kComparedFeatures[k];
    f.ks = k < kDistributionFeatures ? 0.2 : 0.8;
    f.n_reference = f.n_simulated = 10;
    c.features.push_back(f);
  }
  // A pair with no samples on one side has a KS of 0 by convention; it is not a perfect match.
  ClassComparison d = c;
  d.features.front().n_simulated = 0;
  d.features.front().ks = 0.0;
  d.features.back().n_reference = 0;
  d.features.back().ks = 0.0;
  const MeanKs m = mean_ks({c, d});
  EXPECT_EQ(m.distribution_pairs, 2 * kDistributionFeatures - 1);
  EXPECT_EQ(m.dynamics_pairs, 2 * (kComparedFeatures.size() - kDistributionFeatures) - 1);
  EXPECT_NEAR(m.distributions, 0.2, 1e-12);
  EXPECT_NEAR(m.dynamics, 0.8, 1e-12);
  EXPECT_TRUE(std::isnan(mean_ks({}).distributions));
  EXPECT_TRUE(std::isnan(mean_ks({}).dynamics));
}

TEST(FeatureCompare, ComparisonSplitsTheAngleAtTheLowForceLimit) {
  std::vector<LabelledRow> ref{row(1.0, 3.0, 0.01, "c"), row(20.0, 0.1, 0.02, "c")};
  std::vector<LabelledRow> sim{row(1.0, 3.0, 0.01, "c"), row(20.0, 0.1, 0.02, "c"), row(0.5, 1.5, 0.0, "x")};
  const auto c = compare_features(ref, {0, 1}, sim, {"c"}, 0.01);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].n_reference, 2u);
  EXPECT_EQ(c[0].n_simulated, 2u);  // the other class's row is not counted
  EXPECT_DOUBLE_EQ(c[0].below_1n_reference, 0.0);
  EXPECT_DOUBLE_EQ(c[0].below_low_reference, 0.5);
  for (const auto& f : c[0].features) {
    EXPECT_DOUBLE_EQ(f.ks, 0.0) << f.feature;
    if (f.feature == "angle_low_force") {
      EXPECT_EQ(f.n_reference, 1u);
    }
  }
}
