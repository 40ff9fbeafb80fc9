#include "sim/feature_compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

namespace sharc::sim {

std::vector<std::size_t> class_half(const std::vector<LabelledRow>& rows, Half half) {
  std::map<std::string, std::size_t> total, seen;
  for (const auto& r : rows) ++total[r.label];
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t k = seen[rows[i].label]++;
    const bool first = k < total[rows[i].label] / 2;
    if (half == Half::All || (half == Half::First) == first) out.push_back(i);
  }
  return out;
}

double ks_statistic(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return 0.0;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  // Walk both sorted samples; at every distinct value, both empirical CDFs include all ties.
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  return d;
}

double quantile_sorted(const std::vector<double>& s, double p) {
  if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(s.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (pos - static_cast<double>(lo)) * (s[hi] - s[lo]);
}

namespace {

// Consecutive rows of one class: runs of indices whose rows follow each other in time.
std::vector<std::vector<std::size_t>> consecutive_runs(const std::vector<LabelledRow>& rows,
                                                       const std::vector<std::size_t>& index, const std::string& label,
                                                       double row_dt) {
  std::vector<std::vector<std::size_t>> runs;
  std::size_t previous = std::numeric_limits<std::size_t>::max();
  for (std::size_t i : index) {
    if (rows[i].label != label) continue;
    bool follows = previous != std::numeric_limits<std::size_t>::max() && i == previous + 1;
    if (follows) {
      const LabelledRow& a = rows[previous];
      const LabelledRow& b = rows[i];
      if (a.user != b.user) follows = false;
      if (a.t >= 0.0 && b.t >= 0.0 && !(b.t - a.t > 0.0 && b.t - a.t <= 1.5 * row_dt)) follows = false;
    }
    if (!follows) runs.emplace_back();
    runs.back().push_back(i);
    previous = i;
  }
  return runs;
}

}  // namespace

std::vector<double> feature_samples(const std::vector<LabelledRow>& rows, const std::vector<std::size_t>& index,
                                    const std::string& label, const std::string& feature, double row_dt) {
  std::vector<double> v;
  const bool rate_low = feature == "distance_rate_low_force", rate_high = feature == "distance_rate_high_force";
  if (feature == "onset" || feature == "low_force_run" || rate_low || rate_high) {
    for (const auto& run : consecutive_runs(rows, index, label, row_dt)) {
      const auto force = [&](std::size_t k) { return rows[run[k]].features.force_norm; };
      if (rate_low || rate_high) {
        for (std::size_t k = 1; k < run.size(); ++k) {
          const bool low_before = force(k - 1) < kLowForce, low_now = force(k) < kLowForce;
          if (low_before != low_now || low_now != rate_low) continue;
          const LabelledRow& a = rows[run[k - 1]];
          const LabelledRow& b = rows[run[k]];
          const double dt = a.t >= 0.0 && b.t >= 0.0 ? b.t - a.t : row_dt;  // consecutive: 0 < dt <= 1.5 row_dt
          v.push_back((b.features.distance - a.features.distance) / dt);
        }
      } else if (feature == "onset") {
        for (std::size_t k = 1; k < run.size(); ++k) {
          if (!(force(k - 1) < kLowForce && force(k) >= kLowForce)) continue;
          for (std::size_t j = k; j < run.size() && force(j) >= kLowForce; ++j) {
            if (force(j) >= kOnsetForce) {
              v.push_back(static_cast<double>(j - (k - 1)) * row_dt);
              break;
            }
          }
        }
      } else {
        std::size_t length = 0;
        for (std::size_t k = 0; k < run.size(); ++k) {
          if (force(k) < kLowForce) {
            ++length;
          } else if (length > 0) {
            v.push_back(static_cast<double>(length) * row_dt);
            length = 0;
          }
        }
        if (length > 0) v.push_back(static_cast<double>(length) * row_dt);
      }
    }
    return v;
  }
  for (std::size_t i : index) {
    const LabelledRow& r = rows[i];
    if (r.label != label) continue;
    const Features& f = r.features;
    if (feature == "force_norm") v.push_back(f.force_norm);
    else if (feature == "angle") v.push_back(f.angle);
    else if (feature == "angle_low_force") { if (f.force_norm < kLowForce) v.push_back(f.angle); }
    else if (feature == "angle_high_force") { if (f.force_norm >= kLowForce) v.push_back(f.angle); }
    else if (feature == "distance") v.push_back(f.distance);
    else if (feature == "distance_low_force") { if (f.force_norm < kLowForce) v.push_back(f.distance); }
    else if (feature == "distance_high_force") { if (f.force_norm >= kLowForce) v.push_back(f.distance); }
  }
  return v;
}

std::vector<ClassComparison> compare_features(const std::vector<LabelledRow>& reference,
                                              const std::vector<std::size_t>& reference_index,
                                              const std::vector<LabelledRow>& simulated,
                                              const std::vector<std::string>& labels, double row_dt) {
  std::vector<std::size_t> all(simulated.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<ClassComparison> out;
  for (const std::string& label : labels) {
    ClassComparison c;
    c.label = label;
    const auto below = [&](const std::vector<double>& f, double limit) {
      if (f.empty()) return 0.0;
      return static_cast<double>(std::count_if(f.begin(), f.end(), [limit](double x) { return x < limit; })) /
             static_cast<double>(f.size());
    };
    const auto f_ref = feature_samples(reference, reference_index, label, "force_norm", row_dt);
    const auto f_sim = feature_samples(simulated, all, label, "force_norm", row_dt);
    c.n_reference = f_ref.size();
    c.n_simulated = f_sim.size();
    c.below_1n_reference = below(f_ref, 1.0);
    c.below_1n_simulated = below(f_sim, 1.0);
    c.below_low_reference = below(f_ref, kLowForce);
    c.below_low_simulated = below(f_sim, kLowForce);
    for (const char* feature : kComparedFeatures) {
      FeatureComparison fc;
      fc.label = label;
      fc.feature = feature;
      auto a = feature_samples(reference, reference_index, label, feature, row_dt);
      auto b = feature_samples(simulated, all, label, feature, row_dt);
      fc.n_reference = a.size();
      fc.n_simulated = b.size();
      fc.ks = ks_statistic(a, b);
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      for (std::size_t q = 0; q < kReportQuantiles.size(); ++q) {
        fc.q_reference[q] = quantile_sorted(a, kReportQuantiles[q]);
        fc.q_simulated[q] = quantile_sorted(b, kReportQuantiles[q]);
      }
      c.features.push_back(fc);
    }
    out.push_back(std::move(c));
  }
  return out;
}

MeanKs mean_ks(const std::vector<ClassComparison>& cs) {
  MeanKs m;
  for (const auto& c : cs)
    for (const auto& f : c.features) {
      if (f.n_reference == 0 || f.n_simulated == 0) continue;  // no samples: no distance to average
      const bool distribution =
          std::find(kComparedFeatures.begin(), kComparedFeatures.begin() + kDistributionFeatures, f.feature) !=
          kComparedFeatures.begin() + kDistributionFeatures;
      (distribution ? m.distributions : m.dynamics) += f.ks;
      ++(distribution ? m.distribution_pairs : m.dynamics_pairs);
    }
  // No pair: no mean (NaN, which the JSON writes as null).
  const auto mean = [](double sum, std::size_t n) {
    return n > 0 ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
  };
  m.distributions = mean(m.distributions, m.distribution_pairs);
  m.dynamics = mean(m.dynamics, m.dynamics_pairs);
  return m;
}

std::string format_comparison(const std::vector<ClassComparison>& cs) {
  std::ostringstream o;
  char buf[256];
  for (const auto& c : cs) {
    std::snprintf(buf, sizeof buf,
                  "== %s: %zu reference rows, %zu simulated; below 1 N %.1f %% vs %.1f %%, below %.0f N %.1f %% vs "
                  "%.1f %%\n",
                  c.label.c_str(), c.n_reference, c.n_simulated, 100.0 * c.below_1n_reference,
                  100.0 * c.below_1n_simulated, kLowForce, 100.0 * c.below_low_reference,
                  100.0 * c.below_low_simulated);
    o << buf;
    std::snprintf(buf, sizeof buf, "%-24s %-4s %6s %8s %8s %8s %8s %8s %8s %8s %6s\n", "feature", "", "n", "q05",
                  "q10", "q25", "q50", "q75", "q90", "q95", "KS");
    o << buf;
    for (const auto& f : c.features) {
      for (int which = 0; which < 2; ++which) {
        const auto& q = which == 0 ? f.q_reference : f.q_simulated;
        std::snprintf(buf, sizeof buf, "%-24s %-4s %6zu", which == 0 ? f.feature.c_str() : "", which == 0 ? "real" : "sim",
                      which == 0 ? f.n_reference : f.n_simulated);
        o << buf;
        for (double v : q) {
          std::snprintf(buf, sizeof buf, " %8.3f", v);
          o << buf;
        }
        if (which == 1) {
          std::snprintf(buf, sizeof buf, " %6.3f", f.ks);
          o << buf;
        }
        o << '\n';
      }
    }
  }
  const MeanKs m = mean_ks(cs);
  if (m.distribution_pairs > 0) {
    std::snprintf(buf, sizeof buf, "mean KS over %zu class-feature pairs: %.3f\n", m.distribution_pairs, m.distributions);
    o << buf;
  }
  if (m.dynamics_pairs > 0) {
    std::snprintf(buf, sizeof buf, "mean KS over %zu class-dynamics pairs (distance rates): %.3f\n", m.dynamics_pairs,
                  m.dynamics);
    o << buf;
  }
  return o.str();
}

}  // namespace sharc::sim
