#include "sim/passive_session.hpp"

#include "sim/case_study_operator.hpp"
#include "sim/feature_compare.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <utility>

namespace sharc::sim {

namespace {

struct Stretch {
  std::size_t begin, end;  // [begin, end)
};

struct MovePeaks {
  int count = 0;      // sub-movements
  double peak = 0.0;  // the move's largest smoothed speed [m/s]
};

// Speed peaks of one move: local maxima of the speed smoothed over ~0.2 s that reach 20 % of the
// move's peak and are separated from the previous counted peak by a dip of at least 10 % of it.
MovePeaks count_peaks(const std::vector<double>& speed, std::size_t begin, std::size_t end, double dt) {
  const auto half = static_cast<std::size_t>(std::max(1.0, std::round(0.1 / dt)));
  std::vector<double> s;
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t a = i >= begin + half ? i - half : begin, b = std::min(end, i + half + 1);
    s.push_back(std::accumulate(speed.begin() + static_cast<long>(a), speed.begin() + static_cast<long>(b), 0.0) /
                static_cast<double>(b - a));
  }
  if (s.empty()) return {};
  const double peak = *std::max_element(s.begin(), s.end());
  int peaks = 0;
  double low_since = s[0], high = -1.0;
  bool armed = true;
  for (std::size_t i = 1; i + 1 < s.size(); ++i) {
    low_since = std::min(low_since, s[i]);
    if (high >= 0.0 && high - low_since >= 0.1 * peak) armed = true;
    if (s[i] >= s[i - 1] && s[i] > s[i + 1] && s[i] >= 0.2 * peak && armed) {
      ++peaks;
      high = s[i];
      low_since = s[i];
      armed = false;
    } else if (!armed && s[i] > high) {
      high = s[i];
      low_since = s[i];
    }
  }
  return {std::max(peaks, 1), peak};
}

// Least-squares slope and intercept of log(y) on log(x) (positive pairs only); none with fewer than
// two distinct x.
std::optional<std::pair<double, double>> log_log_fit(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  double n = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0 && y[i] > 0.0)) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    n += 1.0;
  }
  const double var = sxx - sx * sx / std::max(n, 1.0);
  if (n < 2.0 || var < 1e-12) return std::nullopt;
  const double slope = (sxy - sx * sy / n) / var;
  return std::pair{slope, (sy - slope * sx) / n};
}

}  // namespace

namespace {

// The speed of a pose stream: the displacement over +-w samples divided by its time.
std::vector<double> smoothed_speed(const std::vector<Vec3>& p, std::size_t w, double dt) {
  const std::size_t n = p.size();
  std::vector<double> speed(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= w ? i - w : 0, b = std::min(n - 1, i + w);
    speed[i] = b > a ? (p[b] - p[a]).norm() / (static_cast<double>(b - a) * dt) : 0.0;
  }
  return speed;
}

// Moving stretches, joined across stops shorter than min_stop, and those that cover min_move between
// their ends; the joined stops are counted as hesitations.
std::vector<Stretch> find_moves(const std::vector<Vec3>& p, const std::vector<double>& speed, double dt,
                                const MotionSegmentation& seg, int& hesitations) {
  const std::size_t n = p.size();
  std::vector<Stretch> moves;
  std::vector<int> stops_inside;
  std::size_t i = 0;
  while (i < n) {
    while (i < n && speed[i] <= seg.moving_speed) ++i;
    if (i == n) break;
    const std::size_t start = i;
    while (i < n && speed[i] > seg.moving_speed) ++i;
    if (!moves.empty() && static_cast<double>(start - moves.back().end) * dt < seg.min_stop) {
      moves.back().end = i;
      ++stops_inside.back();
    } else {
      moves.push_back({start, i});
      stops_inside.push_back(0);
    }
  }
  std::vector<Stretch> kept;
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const Stretch& s = moves[k];
    if ((p[s.end - 1] - p[s.begin]).norm() < seg.min_move) continue;
    kept.push_back(s);
    hesitations += stops_inside[k];
  }
  return kept;
}

// What motion_stats() collects over the sessions before it summarises.
struct MotionSamples {
  std::vector<double> speeds, durations, long_rises, short_rises;
  double dwell_time = 0.0, peaks = 0.0;
  int stops = 0;  // between consecutive moves of a session
};

void add_move(const std::vector<Vec3>& p, const std::vector<double>& speed, const Stretch& s, double dt,
              MotionStats& m, MotionSamples& acc) {
  double length = 0.0;
  for (std::size_t k = s.begin + 1; k < s.end; ++k) length += (p[k] - p[k - 1]).norm();
  m.path_length += length;
  const double between_ends = (p[s.end - 1] - p[s.begin]).norm();
  m.path_ratios.push_back(length / between_ends);
  acc.durations.push_back(static_cast<double>(s.end - s.begin) * dt);
  const MovePeaks mp = count_peaks(speed, s.begin, s.end, dt);
  acc.peaks += mp.count;
  m.move_lengths.push_back(between_ends);
  m.move_peak_speeds.push_back(mp.peak);
  double top = p[s.begin].z();
  for (std::size_t k = s.begin; k < s.end; ++k) top = std::max(top, p[k].z());
  (between_ends >= kLongMove ? acc.long_rises : acc.short_rises)
      .push_back(top - std::max(p[s.begin].z(), p[s.end - 1].z()));
  ++m.moves;
}

void add_session(const std::vector<Vec3>& p, double dt, const MotionSegmentation& seg, MotionStats& m,
                 MotionSamples& acc) {
  if (p.size() < 2) return;
  const auto w = static_cast<std::size_t>(std::max(1.0, std::round(seg.speed_window / dt)));
  const std::vector<double> speed = smoothed_speed(p, w, dt);
  const std::vector<Stretch> kept = find_moves(p, speed, dt, seg, m.hesitations);
  if (kept.empty()) return;
  const std::size_t t0 = kept.front().begin, t1 = kept.back().end;
  m.task_time += static_cast<double>(t1 - t0) * dt;
  for (std::size_t k = t0; k < t1; ++k) {
    acc.speeds.push_back(speed[k]);
    if (speed[k] <= seg.moving_speed) acc.dwell_time += dt;
  }
  for (const Stretch& s : kept) {
    add_move(p, speed, s, dt, m, acc);
    if (&s != &kept.front()) ++acc.stops;
  }
}

void summarise(MotionSamples& acc, MotionStats& m) {
  m.dwell_fraction = m.task_time > 0.0 ? acc.dwell_time / m.task_time : 0.0;
  std::vector<double> r = m.path_ratios;
  std::sort(r.begin(), r.end());
  m.path_ratio_median = quantile_sorted(r, 0.5);
  m.path_ratio_mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(r.size());
  std::sort(acc.speeds.begin(), acc.speeds.end());
  for (std::size_t q = 0; q < kSpeedQuantiles.size(); ++q)
    m.speed_quantiles[q] = quantile_sorted(acc.speeds, kSpeedQuantiles[q]);
  m.speed_mean = std::accumulate(acc.speeds.begin(), acc.speeds.end(), 0.0) / static_cast<double>(acc.speeds.size());
  const auto median_of = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return quantile_sorted(v, 0.5);  // NaN when empty
  };
  m.move_duration_median = median_of(std::move(acc.durations));
  m.submovements_per_move = acc.peaks / m.moves;
  m.rise_long_median = median_of(acc.long_rises);
  m.rise_short_median = median_of(acc.short_rises);
  m.dwell_per_stop = acc.stops > 0 ? acc.dwell_time / acc.stops : std::numeric_limits<double>::quiet_NaN();
  if (const auto fit = log_log_fit(m.move_lengths, m.move_peak_speeds)) {
    m.speed_amplitude_exponent = fit->first;
    m.peak_speed_at_reference = std::exp(fit->second + fit->first * std::log(kReachReferenceLength));
  }
}

}  // namespace

MotionStats motion_stats(const std::vector<std::vector<Vec3>>& sessions, double dt, const MotionSegmentation& seg) {
  if (!(dt > 0.0)) throw std::invalid_argument("motion_stats: dt must be > 0");
  MotionStats m;
  MotionSamples acc;
  for (const auto& p : sessions) add_session(p, dt, seg, m, acc);
  if (m.moves == 0) return m;
  summarise(acc, m);
  return m;
}

std::vector<double> task_window(const std::vector<double>& f, double threshold) {
  std::size_t first = f.size(), last = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i] > threshold) {
      first = std::min(first, i);
      last = i;
    }
  }
  if (first >= f.size()) return {};
  return std::vector<double>(f.begin() + static_cast<long>(first), f.begin() + static_cast<long>(last) + 1);
}

PassiveSession simulate_passive_session(const ControllerConfig& controller, const CaseStudyConfig& case_study,
                                        const PassiveSessionOptions& o) {
  if (o.users < 1 || o.users > 100000) throw std::invalid_argument("users must be in [1, 100000]");
  if (o.trials < 1 || o.trials > 100) throw std::invalid_argument("trials must be in [1, 100]");
  if (!(o.sample_rate > 0.0 && o.sample_rate <= 1.0 / controller.period))
    throw std::invalid_argument("sample rate must be in (0, 1 / period]");
  CaseStudyRun run;
  run.controller = controller;
  run.config = case_study;
  run.config.users = 1;  // one user at a time, so the population's ids can be chosen freely
  run.config.trials = o.trials;
  run.modes = {"passive"};
  run.plant = plant_factory(o.mujoco);
  const auto decimation = std::max<long>(1, std::lround(1.0 / (o.sample_rate * controller.period)));
  PassiveSession session;
  for (int u = 0; u < o.users; ++u) {
    const int user = o.first_user + u;
    run.make_operator = [&](int, unsigned seed) -> std::unique_ptr<GoalOperator> {
      const UserParams params = o.population.draw(o.population_seed, static_cast<std::uint64_t>(user));
      auto op = std::make_unique<CaseStudyOperator>(params, seed, case_study.dwell_time, case_study.action_timeout);
      op->set_load(controller.admittance.damping.x(), controller.admittance.mass.x(), controller.safety.max_velocity);
      return op;
    };
    run.config.seed = o.seed + static_cast<unsigned>(user) * 7u;
    std::map<int, std::vector<double>> force;
    std::map<int, std::vector<Vec3>> position;
    std::map<int, long> steps;
    run.trace = [&](const StepTrace& s) {
      if (!s.task || steps[s.trial]++ % decimation != 0) return;
      force[s.trial].push_back(s.force_processed.norm());
      position[s.trial].push_back(s.position);
    };
    (void)run_case_study(run);
    for (auto& [trial, f] : force) {
      const auto window = task_window(f);
      session.force_norm.insert(session.force_norm.end(), window.begin(), window.end());
      session.duration += static_cast<double>(f.size()) / o.sample_rate;
      session.positions.push_back(std::move(position[trial]));
    }
  }
  session.force = force_stats(session.force_norm);
  session.motion = motion_stats(session.positions, 1.0 / o.sample_rate);
  return session;
}

}  // namespace sharc::sim
