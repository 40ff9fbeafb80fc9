#include "sim/case_study_report.hpp"

#include "io/atomic_file.hpp"
#include "io/gnuplot.hpp"
#include "sim/statistics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace sharc::sim {

namespace {

std::string stem(bool shared, int user, int trial) {
  return std::string(shared ? "shared" : "passive") + "_u" + std::to_string(user) + "_t" + std::to_string(trial);
}

// The numeric fields of the data lines of a case-study log (the first two lines are a comment and the
// header); unreadable lines are skipped.
std::vector<std::vector<double>> read_log(const std::filesystem::path& file, int header_lines) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(file);
  std::string line;
  for (int i = 0; i < header_lines && std::getline(in, line); ++i) {
  }
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    bool ok = true;
    while (std::getline(cells, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) ok = false;
      row.push_back(v);
    }
    if (ok && !row.empty()) rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

FigureTrial choose_figure_trial(const std::filesystem::path& dir, const CaseStudyConfig& config) {
  FigureTrial best;
  int best_classes = -1;
  for (int user = 0; user < config.users; ++user) {
    for (int trial = 0; trial < config.trials; ++trial) {
      // decisions: action,when,candidate,x0,y0,x1,y1,behaviour,selected,goal
      std::array<bool, 5> seen{};
      for (const auto& row : read_log(dir / (stem(true, user, trial) + "_decisions.csv"), 2)) {
        if (row.size() < 8) continue;
        const auto b = static_cast<int>(row[7]);
        if (b >= 1 && b <= 4) seen[static_cast<std::size_t>(b)] = true;
      }
      const int classes = static_cast<int>(std::count(seen.begin() + 1, seen.end(), true));
      if (classes > best_classes) {
        best_classes = classes;
        best = FigureTrial{user, trial, classes};
      }
    }
  }
  return best;
}

namespace {

// The hand force of a trial's log: mean and largest |F| [N], and the last time stamp [s].
// log columns: t,x,y,z,hand_force,fatigue,hand_fx,hand_fy,hand_fz,behaviour,mode,selected,goal,action,status
struct LogForce {
  double mean = 0.0, max = 0.0, end = 0.0;
};

LogForce log_force(const std::filesystem::path& file) {
  LogForce f;
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& row : read_log(file, 2)) {
    if (row.size() < 5) continue;
    f.end = std::max(f.end, row[0]);
    sum += row[4];
    f.max = std::max(f.max, row[4]);
    ++n;
  }
  f.mean = n ? sum / static_cast<double>(n) : 0.0;
  return f;
}

// The log files of the trial the figures show, and its name in their titles.
struct FigureFiles {
  std::string which, shared_log, passive_log, decisions;
};

// Fig. 5: the shared-mode hand force, the same trial's passive mean and maximum as reference lines.
std::string force_script(const FigureFiles& files, const LogForce& shared, const LogForce& passive) {
  std::ostringstream a;
  a << "set terminal pngcairo size 1100,480 font ',11'\nset output OUTPUT\n"
    << "set datafile separator ','\nset grid\nset key outside right top vertical box\n"
    << "set rmargin 30\n"
    << "set title 'Operator force in shared mode (" << files.which << "), against the same trial in passive mode'\n"
    << "set xlabel 'time [s]'\nset ylabel '|F| [N]'\nset xrange [0:" << std::ceil(shared.end) << "]\n"
    << "set yrange [0:" << std::ceil(1.1 * std::max({passive.max, shared.max, 10.0})) << "]\n"
    << "plot '" << files.shared_log << "' using 1:5 every ::2 with lines lw 1.2 lc rgb '#cc2222' title 'shared',\\\n"
    << "  " << shared.mean << " with lines dt 4 lw 2 lc rgb '#cc2222' title sprintf('shared mean %.1f N', "
    << shared.mean << "),\\\n"
    << "  " << passive.mean << " with lines dt 2 lw 2 lc rgb '#222222' title sprintf('passive mean %.1f N', "
    << passive.mean << "),\\\n"
    << "  " << passive.max << " with lines dt 3 lw 2 lc rgb '#555555' title sprintf('passive max %.1f N', "
    << passive.max << ")\n";
  return a.str();
}

// The workspace frame [m]: the targets, the start, both executed paths and the robot's base (0, 0)
// with a margin, so nothing is clipped.
struct Frame {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;

  void include(const Vec3& p) {
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
    y_min = std::min(y_min, p.y());
    y_max = std::max(y_max, p.y());
  }
};

Frame workspace_frame(const std::filesystem::path& dir, const CaseStudyConfig& config, const FigureFiles& files) {
  Frame frame;
  for (const auto& p : config.objects) frame.include(p);
  for (const auto& p : config.places) frame.include(p);
  frame.include(config.start);
  for (const auto* log : {&files.shared_log, &files.passive_log})
    for (const auto& row : read_log(dir / *log, 2))
      if (row.size() >= 3) frame.include(Vec3(row[1], row[2], 0.0));
  return frame;
}

// Fig. 4: top view with the objects, places, start and robot base, the virtual trajectories coloured by
// class at each decision, and the executed paths of both modes on top.
std::string workspace_script(const CaseStudyConfig& config, const FigureFiles& files, const Frame& frame) {
  constexpr double kMargin = 0.08;  // [m]
  std::ostringstream targets;
  for (const auto& p : config.objects) targets << p.x() << ',' << p.y() << ",1\n";
  for (const auto& p : config.places) targets << p.x() << ',' << p.y() << ",2\n";
  const std::string& decisions = files.decisions;
  std::ostringstream b;
  // Class colours (the virtual trajectories): grey accompany, blue opposite, red coinciding, orange
  // deviation. The executed paths are drawn last, in black (shared) and purple (passive), so they are
  // on top and never read as a class.
  b << "set terminal pngcairo size 1100,900 font ',11'\nset output OUTPUT\n"
    << "set datafile separator ','\nset size ratio -1\nset grid\n"
    << "set key outside right top vertical box spacing 1.3\n"
    << "set title \"Workspace, top view (shared mode, " << files.which << ")\\nvirtual trajectories by class: thick at each "
       "decision, thin at the operator's first push and on arrival; executed paths of both modes\"\n"
    << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n"
    << "set xrange [" << frame.x_min - kMargin << ":" << frame.x_max + kMargin << "]\n"
    << "set yrange [" << frame.y_min - kMargin << ":" << frame.y_max + kMargin << "]\n"
    << "$targets << EOD\n" << targets.str() << "EOD\n"
    << "$start << EOD\n" << config.start.x() << ',' << config.start.y() << "\nEOD\n"
    << "$base << EOD\n0,0\nEOD\n"
    << "class_color(b) = b == 1 ? 0x888888 : b == 2 ? 0x2255cc : b == 3 ? 0xdd2222 : b == 4 ? 0xee9900 : 0x000000\n"
    // The thin snapshots (first push, arrival) go on top of the thick ones (decisions), so a class seen
    // only at a snapshot is not hidden under a decision's line along the same path.
    << "plot '" << decisions << "' using ($2 == 1 ? $4 : NaN):5:($6-$4):($7-$5):(class_color($8)) every ::1 "
       "with vectors nohead lw 3 lc rgb variable notitle,\\\n"
    << "  '" << decisions << "' using ($2 == 1 ? NaN : $4):5:($6-$4):($7-$5):(class_color($8)) every ::1 "
       "with vectors nohead lw 1.2 lc rgb variable notitle,\\\n"
    << "  NaN with lines lw 2.5 lc rgb '#888888' title 'accompany',\\\n"
    << "  NaN with lines lw 2.5 lc rgb '#2255cc' title 'opposite',\\\n"
    << "  NaN with lines lw 2.5 lc rgb '#dd2222' title 'coinciding',\\\n"
    << "  NaN with lines lw 2.5 lc rgb '#ee9900' title 'deviation',\\\n"
    << "  '" << files.passive_log << "' using 2:3 every ::2 with lines lc rgb '#8e44ad' lw 1.5 dt 2 title 'path, passive',\\\n"
    << "  '" << files.shared_log << "' using 2:3 every ::2 with lines lc rgb '#000000' lw 2 title 'path, shared',\\\n"
    << "  $targets using 1:2:($3 == 1 ? 7 : 5) with points pt variable ps 2.5 lc rgb '#117711' notitle,\\\n"
    << "  NaN with points pt 7 ps 2 lc rgb '#117711' title 'object',\\\n"
    << "  NaN with points pt 5 ps 2 lc rgb '#117711' title 'place',\\\n"
    << "  $start using 1:2 with points pt 9 ps 2.5 lc rgb '#000000' title 'start',\\\n"
    << "  $base using 1:2 with points pt 3 ps 3 lw 2 lc rgb '#000000' title 'robot base'\n";
  return b.str();
}

// The classified behaviour and the controller mode over time: two panels on one time axis, with fixed
// margins so that the plotting areas line up whatever the tic labels.
std::string modes_script(const FigureFiles& files, double end) {
  std::ostringstream c;
  c << "set terminal pngcairo size 1100,560 font ',11'\nset output OUTPUT\n"
    << "set datafile separator ','\nset multiplot layout 2,1 title 'Shared mode (" << files.which
    << "): classified behaviour and controller mode'\nset grid\n"
    << "set lmargin at screen 0.13\nset rmargin at screen 0.97\nset xrange [0:" << std::ceil(end) << "]\n"
    << "set tmargin at screen 0.90\nset bmargin at screen 0.53\n"
    << "set ylabel 'behaviour'\nset ytics ('none' 0, 'accompany' 1, 'opposite' 2, 'coinciding' 3, 'deviation' 4)\n"
    << "set yrange [-0.5:4.5]\nset format x ''\nunset xlabel\n"
    << "plot '" << files.shared_log << "' using 1:10 every ::2 with steps lc rgb '#cc2222' notitle\n"
    << "set tmargin at screen 0.47\nset bmargin at screen 0.10\nset format x '%g'\n"
    << "set ylabel 'mode'\nset ytics ('idle' 0, 'active' 1, 'guiding' 2, 'passive' 3, 'hold' 4)\nset xlabel 'time [s]'\n"
    << "plot '" << files.shared_log << "' using 1:11 every ::2 with steps lc rgb '#2255cc' notitle\n"
    << "unset multiplot\n";
  return c.str();
}

}  // namespace

void write_figures(const std::filesystem::path& dir, const CaseStudyConfig& config, const CaseStudyResult& result) {
  if (!result.find("passive") || !result.find("shared")) return;  // the figures compare these two
  const FigureTrial ft = choose_figure_trial(dir, config);
  const FigureFiles files{"user " + std::to_string(ft.user) + ", trial " + std::to_string(ft.trial),
                          stem(true, ft.user, ft.trial) + ".csv", stem(false, ft.user, ft.trial) + ".csv",
                          stem(true, ft.user, ft.trial) + "_decisions.csv"};
  const LogForce shared = log_force(dir / files.shared_log);
  const LogForce passive = log_force(dir / files.passive_log);
  io::plot_png(dir / "force_shared.png", force_script(files, shared, passive));
  io::plot_png(dir / "workspace.png", workspace_script(config, files, workspace_frame(dir, config, files)));
  io::plot_png(dir / "modes.png", modes_script(files, shared.end));
}

namespace {

// The first shared mode and passive, the pair Table 3 and force_mean_p compare (either may be absent).
std::pair<const ModeResult*, const ModeResult*> shared_and_passive(const CaseStudyResult& r) {
  const ModeResult* shared = nullptr;
  for (const ModeResult& m : r.modes)
    if (m.shared && !shared) shared = &m;
  return {shared, r.find("passive")};
}

double prediction_accuracy(const ModeResult& m) {
  return m.predictions ? static_cast<double>(m.predictions_correct) / m.predictions : 0.0;
}

double energy_per_action(const ModeResult& m) {
  return m.energy_actions ? m.energy_injected_total / m.energy_actions : 0.0;
}

// `value` printed with a printf `format` of one number.
std::string cell_text(const char* format, double value) {
  char cell[64];
  std::snprintf(cell, sizeof cell, format, value);
  return cell;
}

// Table 3 of the paper: fatigue and force statistics, shared (S) against passive (P).
void write_table3(std::ostream& o, const ModeResult& shared, const ModeResult& passive) {
  o << "Table 3 (simulated): operator effort, " << shared.mode << " (S) vs passive (P)\n";
  o << "                     min       max      mean       std\n";
  auto row = [&](const char* name, const Stats& s) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-14s %9.2f %9.2f %9.2f %9.2f\n", name, s.min, s.max, s.mean, s.std);
    o << buf;
  };
  row("Fatigue (S)", shared.fatigue);
  row("Fatigue (P)", passive.fatigue);
  row("Force (S) [N]", shared.force);
  row("Force (P) [N]", passive.force);
  o << "\n";
}

// The comparison of every mode: one column per mode, one line per measure.
class ComparisonTable {
 public:
  ComparisonTable(std::ostream& o, const CaseStudyResult& r, const ModeResult* passive) : o_(o), r_(r), passive_(passive) {
    for (const ModeResult& m : r.modes) width_ = std::max(width_, static_cast<int>(m.mode.size()) + 2);
  }

  void header() {
    left("");
    for (const ModeResult& m : r_.modes) cell(m.mode);
    o_ << "\n";
  }
  //! A line named `name` with `text(mode)` in each mode's column.
  template <class Text>
  void line(const char* name, Text text) {
    left(name);
    for (const ModeResult& m : r_.modes) cell(text(m));
    o_ << "\n";
  }
  //! A line of `value(mode)` with its change against passive ("12.30 (-40%)"), passive's own plain.
  template <class Value>
  void relative(const char* name, Value value) {
    line(name, [&](const ModeResult& m) {
      if (!passive_ || &m == passive_ || value(*passive_) == 0.0) return cell_text("%.2f", value(m));
      const double v = value(m), reference = value(*passive_);
      char text[64];
      std::snprintf(text, sizeof text, "%.2f (%+.0f%%)", v, 100.0 * (v - reference) / reference);
      return std::string(text);
    });
  }

 private:
  void left(const char* name) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%-26s", name);
    o_ << buf;
  }
  void cell(const std::string& text) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%*s", width_, text.c_str());
    o_ << buf;
  }

  std::ostream& o_;
  const CaseStudyResult& r_;
  const ModeResult* passive_;
  int width_ = 15;  // wide enough for the longest mode name and a space
};

// Force, fatigue, path and time: what the operator spends.
void write_effort_lines(ComparisonTable& t) {
  t.relative("mean force [N]", [](const ModeResult& m) { return m.force.mean; });
  t.line("  95 % CI over users [N]", [](const ModeResult& m) {
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.2f-%.2f", m.force_mean_ci95[0], m.force_mean_ci95[1]);
    return std::string(cell);
  });
  t.line("max force [N]", [](const ModeResult& m) { return cell_text("%.2f", m.force.max); });
  t.relative("mean fatigue proxy [N]", [](const ModeResult& m) { return m.fatigue.mean; });
  t.relative("path length [m]", [](const ModeResult& m) { return m.path_length; });
  t.relative("completion time [s]", [](const ModeResult& m) { return m.completion_time; });
}

// Tasks, fights and the target prediction: how the work went.
void write_task_lines(ComparisonTable& t) {
  t.line("tasks completed", [](const ModeResult& m) {
    return std::to_string(m.tasks_completed) + "/" + std::to_string(m.tasks_attempted);
  });
  t.line("failed actions", [](const ModeResult& m) { return std::to_string(m.failed_actions); });
  t.line("fight time [s] (>20 N)", [](const ModeResult& m) { return cell_text("%.1f", m.fight_time); });
  t.line("target prediction", [](const ModeResult& m) {
    if (!m.shared) return std::string("-");
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.1f %% (%d)", 100.0 * prediction_accuracy(m), m.predictions);
    return std::string(cell);
  });
  t.line("  mean latency [s]", [](const ModeResult& m) {
    return m.shared ? cell_text("%.2f", m.prediction_latency) : std::string("-");
  });
}

// Holds, the energy put into the hand and the tank: what safety saw.
void write_safety_lines(ComparisonTable& t) {
  t.line("safety holds",
         [](const ModeResult& m) { return std::to_string(safe_stops(m) + m.counters.tracking_holds); });
  t.line("energy into hand [J/act]", [](const ModeResult& m) { return cell_text("%.3f", energy_per_action(m)); });
  t.line("  max over actions [J]", [](const ModeResult& m) { return cell_text("%.3f", m.energy_injected_max); });
  t.line("tank depletions", [](const ModeResult& m) { return std::to_string(m.counters.tank_depletions); });
}

// Changes of the controller's mode per minute of task, and by cause.
void write_mode_change_lines(ComparisonTable& t) {
  t.line("mode changes [1/min]", [](const ModeResult& m) { return cell_text("%.1f", mode_changes_per_minute(m)); });
  for (std::size_t k = 0; k < kModeChangeCauses; ++k) {
    const auto cause = static_cast<ModeChangeCause>(k);
    const std::string name = "  " + std::string(to_string(cause));
    t.line(name.c_str(), [cause](const ModeResult& m) { return cell_text("%.1f", mode_changes_per_minute(m, cause)); });
  }
}

// --targets all or learned: where the candidates came from, and what that cost trial by trial.
void write_learning_lines(std::ostream& o, const CaseStudyResult& r) {
  char buf[256];
  o << "\ncandidate targets: "
    << (r.targets == CaseStudyTargets::All ? "every object and place at every action (typed, not task-aware)"
                                           : "learned from the operator's dwells; each user starts with none")
    << "\n";
  for (const ModeResult& m : r.modes) {
    o << "  " << m.mode << ", mean force by trial [N]:";
    for (std::size_t k = 0; k < m.force_mean_by_trial.size(); ++k) {
      std::snprintf(buf, sizeof buf, " %zu: %.2f", k, m.force_mean_by_trial[k]);
      o << buf;
    }
    o << "\n";
    if (m.learned && m.shared) {
      std::snprintf(buf, sizeof buf,
                    "    at the end of a user's trials: %.1f learned candidates on average; every true target within "
                    "%.3f m of one (horizontally) for 90 %% of the users; %d false candidates over all users\n",
                    m.learned_candidates, m.learned_position_error_p90, m.false_candidates);
      o << buf;
    }
  }
}

}  // namespace

std::string format_table(const CaseStudyResult& r) {
  std::ostringstream o;
  const auto [shared, passive] = shared_and_passive(r);
  if (shared && passive) write_table3(o, *shared, *passive);
  ComparisonTable table(o, r, passive);
  table.header();
  write_effort_lines(table);
  write_task_lines(table);
  write_safety_lines(table);
  write_mode_change_lines(table);
  if (r.targets != CaseStudyTargets::Given) write_learning_lines(o, r);
  if (shared && passive) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "mean force per user, %s vs passive: paired Wilcoxon signed-rank p = %.3g (%zu users)\n",
                  shared->mode.c_str(), wilcoxon_signed_rank_p(shared->user_force_mean, passive->user_force_mean),
                  shared->user_force_mean.size());
    o << buf;
  }
  return o.str();
}

namespace {

// The controller's counters of a mode, summed over its trials, by their names in Counters.
nlohmann::json counters_json(const Counters& counters) {
  nlohmann::json j = nlohmann::json::object();
  Counters::visit_fields(counters, [&](const FieldInfo& f, std::uint64_t n) { j[std::string(f.name)] = n; });
  return j;
}

nlohmann::json mode_json(const ModeResult& m) {
  nlohmann::json j;
  j["force_mean"] = m.force.mean;
  j["force_mean_ci95"] = {m.force_mean_ci95[0], m.force_mean_ci95[1]};
  j["force_max"] = m.force.max;
  j["force_min"] = m.force.min;
  j["force_std"] = m.force.std;
  j["fatigue_mean"] = m.fatigue.mean;
  j["fatigue_max"] = m.fatigue.max;
  j["fatigue_min"] = m.fatigue.min;
  j["fatigue_std"] = m.fatigue.std;
  j["path_length"] = m.path_length;
  j["completion_time"] = m.completion_time;
  j["tasks_completed"] = m.tasks_completed;
  j["tasks_attempted"] = m.tasks_attempted;
  j["failed_actions"] = m.failed_actions;
  j["fight_time"] = m.fight_time;
  j["assisted_time"] = m.assisted_time;
  j["assisted_light_share"] = m.assisted_light_share;
  j["light_share"] = m.light_share;
  j["trials"] = m.trials;
  j["user_force_mean"] = m.user_force_mean;
  j["limit_violations"] = m.limit_violations;
  j["nonfinite_outputs"] = m.nonfinite_outputs;
  j["safe_stops"] = safe_stops(m);
  j["tracking_holds"] = m.counters.tracking_holds;
  j["energy_injected"] = {{"total", m.energy_injected_total},
                          {"per_action", energy_per_action(m)},
                          {"max", m.energy_injected_max},
                          {"actions", m.energy_actions}};
  j["tank_depletions"] = m.counters.tank_depletions;
  j["counters"] = counters_json(m.counters);
  nlohmann::json changes = {{"total", mode_changes_per_minute(m)}};
  for (std::size_t k = 0; k < kModeChangeCauses; ++k) {
    const auto cause = static_cast<ModeChangeCause>(k);
    changes[std::string(to_string(cause))] = mode_changes_per_minute(m, cause);
  }
  j["mode_changes_per_minute"] = changes;
  j["faults"] = {{"injected", m.faults.injected},
                 {"dropouts", m.faults.dropouts},
                 {"nan_bursts", m.faults.nan_bursts},
                 {"spikes", m.faults.spikes},
                 {"drifts", m.faults.drifts},
                 {"limit_violations", m.limit_violations},
                 {"nonfinite_outputs", m.nonfinite_outputs},
                 {"safe_stops", safe_stops(m)},
                 {"tasks_completed", m.tasks_completed}};
  if (!m.force_mean_by_trial.empty()) j["force_mean_by_trial"] = m.force_mean_by_trial;
  if (m.learned) {
    j["learned_candidates"] = m.learned_candidates;
    j["learned_position_error_p90"] = m.learned_position_error_p90;
    j["false_candidates"] = m.false_candidates;
  }
  if (m.shared) {
    j["target_prediction_accuracy"] = prediction_accuracy(m);
    j["target_predictions"] = m.predictions;
    j["target_prediction_latency"] = m.prediction_latency;
    j["target_switches"] = m.counters.target_switches;
    j["decision_restarts"] = m.counters.decision_restarts;
    j["overrides"] = m.counters.overrides;
  }
  return j;
}

// The faults injected and what they did, over all modes.
nlohmann::json faults_json(const CaseStudyResult& r) {
  nlohmann::json f = {{"injected", 0}, {"limit_violations", 0}, {"nonfinite_outputs", 0}, {"safe_stops", 0},
                      {"tasks_completed", 0}, {"tasks_attempted", 0}};
  for (const ModeResult& m : r.modes) {
    f["injected"] = f["injected"].get<std::uint64_t>() + m.faults.injected;
    f["limit_violations"] = f["limit_violations"].get<std::uint64_t>() + m.limit_violations;
    f["nonfinite_outputs"] = f["nonfinite_outputs"].get<std::uint64_t>() + m.nonfinite_outputs;
    f["safe_stops"] = f["safe_stops"].get<std::uint64_t>() + safe_stops(m);
    f["tasks_completed"] = f["tasks_completed"].get<int>() + m.tasks_completed;
    f["tasks_attempted"] = f["tasks_attempted"].get<int>() + m.tasks_attempted;
  }
  return f;
}

}  // namespace

nlohmann::json summary_json(const CaseStudyResult& r) {
  nlohmann::json j;
  std::uint64_t injected = 0;
  for (const ModeResult& m : r.modes) {
    j[m.mode] = mode_json(m);
    injected += m.faults.injected;
  }
  if (injected > 0) j["faults"] = faults_json(r);
  const auto [shared, passive] = shared_and_passive(r);
  if (shared && passive) {
    j["force_mean_p"] = wilcoxon_signed_rank_p(shared->user_force_mean, passive->user_force_mean);
    j["force_mean_p_modes"] = {shared->mode, "passive"};
  }
  return j;
}

}  // namespace sharc::sim
