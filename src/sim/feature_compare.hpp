#pragma once
//! Class-by-class comparison of two intention datasets' feature distributions (`sharc generate
//! --compare-features`): a simulated one against a recording. The recordings hold one contiguous
//! block of rows per class; calibrating on the first half of each block and reporting the second
//! half keeps the calibration honest (the second half is data the simulator was not tuned on).

#include "sharc/features.hpp"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace sharc::sim {

//! One row of a dataset as the comparison sees it.
struct LabelledRow {
  Features features{};
  std::string label;
  double t = -1.0;  //!< time [s]; < 0 when the file has none (rows then are `row_dt` apart)
  int user = -1;    //!< user id; < 0 when the file has none
};

enum class Half { First, Second, All };

//! The rows of each class that fall in `half` of that class's rows, in file order (the class's rows
//! counted in order, so a class recorded as one block is cut at its middle row; an odd count gives
//! the extra row to the second half). Returns row indices, ascending.
[[nodiscard]] std::vector<std::size_t> class_half(const std::vector<LabelledRow>& rows, Half half);

//! Two-sample Kolmogorov-Smirnov statistic D = sup_x |F_a(x) - F_b(x)| of the empirical
//! distributions (0: identical, 1: disjoint). 0 when either sample is empty.
[[nodiscard]] double ks_statistic(std::vector<double> a, std::vector<double> b);

//! Quantile `p` in [0, 1] of `sorted` (ascending), linear between order statistics. NaN when empty.
[[nodiscard]] double quantile_sorted(const std::vector<double>& sorted, double p);

//! Quantiles reported, in this order.
inline constexpr std::array<double, 7> kReportQuantiles{0.05, 0.10, 0.25, 0.50, 0.75, 0.90, 0.95};

//! The features compared per class. Besides the three classifier inputs:
//! - the angle and the distance split at a force of kLowForce, because below it the angle is set by
//!   the resting hand (its drag and weight), above it by the push;
//! - two time courses, read from consecutive rows: `onset` [s], the time the force takes from
//!   kLowForce to kOnsetForce when it rises through kLowForce, and `low_force_run` [s], the duration of
//!   each stretch of rows below kLowForce;
//! - how the distance moves from row to row, `distance_rate_{low,high}_force` [m/s]: (d_k - d_{k-1}) /
//!   row_dt over consecutive rows both below (or both at and above) kLowForce. Its median says whether
//!   the robot drifts off its path while pushed, its spread how fast the distance swings (the lab's
//!   recorded distance swings at about 4 Hz under a push, docs/LEARNING.md 1b). These last two are dynamics, not
//!   distributions of a classifier input, and their KS is averaged apart (kDistributionFeatures).
inline constexpr double kLowForce = 3.0;    //!< [N]
inline constexpr double kOnsetForce = 10.0; //!< [N]
inline constexpr std::array<const char*, 11> kComparedFeatures{
    "force_norm",          "angle", "angle_low_force", "angle_high_force",        "distance",
    "distance_low_force",  "distance_high_force",      "onset",                   "low_force_run",
    "distance_rate_low_force", "distance_rate_high_force"};
//! The first this many of kComparedFeatures are the distributions the calibration is judged by.
inline constexpr std::size_t kDistributionFeatures = 9;

struct FeatureComparison {
  std::string label;
  std::string feature;
  std::size_t n_reference = 0, n_simulated = 0;
  std::array<double, kReportQuantiles.size()> q_reference{}, q_simulated{};
  double ks = 0.0;
};

struct ClassComparison {
  std::string label;
  std::size_t n_reference = 0, n_simulated = 0;
  //! Fractions of rows below 1 N and below kLowForce (the low-force mass).
  double below_1n_reference = 0.0, below_1n_simulated = 0.0;
  double below_low_reference = 0.0, below_low_simulated = 0.0;
  std::vector<FeatureComparison> features;
};

//! Samples of `feature` (one of kComparedFeatures) from the rows `index` of `rows` that carry `label`.
//! Rows without a time are `row_dt` [s] apart; rows with one are consecutive when their times differ by
//! at most 1.5 row_dt (and their users agree).
[[nodiscard]] std::vector<double> feature_samples(const std::vector<LabelledRow>& rows,
                                                  const std::vector<std::size_t>& index, const std::string& label,
                                                  const std::string& feature, double row_dt);

//! Compares, for every label in `labels`, the reference rows `reference_index` with all of `simulated`.
[[nodiscard]] std::vector<ClassComparison> compare_features(const std::vector<LabelledRow>& reference,
                                                            const std::vector<std::size_t>& reference_index,
                                                            const std::vector<LabelledRow>& simulated,
                                                            const std::vector<std::string>& labels, double row_dt);

//! Mean KS statistic over the class-feature pairs, the distributions (the first kDistributionFeatures)
//! and the distance-rate dynamics apart; pairs without samples on either side are left out, and a mean
//! over no pair is NaN.
struct MeanKs {
  double distributions = 0.0, dynamics = 0.0;
  std::size_t distribution_pairs = 0, dynamics_pairs = 0;
};
[[nodiscard]] MeanKs mean_ks(const std::vector<ClassComparison>& c);

//! The comparison as a text table (one block per class).
[[nodiscard]] std::string format_comparison(const std::vector<ClassComparison>& c);

}  // namespace sharc::sim
