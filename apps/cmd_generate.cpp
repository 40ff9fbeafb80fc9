//! `sharc generate`: a labelled intention dataset from simulated users (sim/dataset.hpp), or with
//! --passive-stats the force statistics of a simulated passive-mode session beside a real one.
#include "commands.hpp"
#include "common.hpp"

#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/json_number.hpp"
#include "io/protocol.hpp"
#include "learn/dataset.hpp"
#include "learn/progress.hpp"
#include "sim/dataset.hpp"
#include "sim/feature_compare.hpp"
#include "sim/passive_session.hpp"
#include "sim/population_config.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

namespace sharc::cli {

namespace {

void print_stats_row(const char* name, const sim::ForceStats& s) {
  std::printf("%-22s %8zu %8.2f %8.2f %8.2f %12.2f %10.1f%%\n", name, s.samples, s.mean, s.std, s.max, s.nonzero_mean,
              100.0 * s.zero_fraction);
}

std::vector<sim::LabelledRow> labelled_rows(const learn::Dataset& d) {
  std::vector<sim::LabelledRow> rows(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    rows[i].features = Features{.force_norm = d.x(r, 0), .angle = d.x(r, 1), .distance = d.x(r, 2)};
    rows[i].label = d.class_names[static_cast<std::size_t>(d.y[i])];
    if (d.has_time()) rows[i].t = d.t[i];
    if (d.has_user()) rows[i].user = d.user[i];
  }
  return rows;
}

std::vector<sim::LabelledRow> labelled_rows(const std::vector<sim::DatasetRow>& d) {
  std::vector<sim::LabelledRow> rows(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    rows[i] = sim::LabelledRow{d[i].features, std::string(sim::to_string(d[i].label)), d[i].t, d[i].user};
  return rows;
}

nlohmann::json comparison_json(const std::vector<sim::ClassComparison>& cs) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& c : cs) {
    nlohmann::json jc{{"label", c.label},
                      {"rows_reference", c.n_reference},
                      {"rows_simulated", c.n_simulated},
                      {"below_1n_reference", c.below_1n_reference},
                      {"below_1n_simulated", c.below_1n_simulated},
                      {"below_3n_reference", c.below_low_reference},
                      {"below_3n_simulated", c.below_low_simulated}};
    for (const auto& f : c.features) {
      nlohmann::json q_ref = nlohmann::json::array(), q_sim = nlohmann::json::array();
      for (std::size_t k = 0; k < f.q_reference.size(); ++k) {
        q_ref.push_back(io::json_number(f.q_reference[k]));
        q_sim.push_back(io::json_number(f.q_simulated[k]));
      }
      jc["features"][f.feature] = {{"n_reference", f.n_reference}, {"n_simulated", f.n_simulated},
                                   {"quantiles_reference", q_ref}, {"quantiles_simulated", q_sim}, {"ks", f.ks}};
    }
    j.push_back(jc);
  }
  const sim::MeanKs m = sim::mean_ks(cs);
  return nlohmann::json{{"quantiles", sim::kReportQuantiles},
                        {"classes", j},
                        {"mean_ks", io::json_number(m.distributions)},
                        {"mean_ks_distance_rates", io::json_number(m.dynamics)}};
}

struct GenerateOptions {
  std::string config, model, out, compare, compare_pose, compare_features, data, half = "first", plant = "mujoco";
  std::string distance = "controller", features = "paper", protocol;
  double pose_dt = 0.026;
  int trials = 1;
  bool first_user_given = false;
  double row_dt = 0.01;
  bool json = false;
  int users = 10, first_user = 0;
  std::uint64_t seed = 1;
  std::size_t samples = 10000;
  double rate = 100.0;
  bool passive_stats = false, quiet = false;
};

void declare_options(CLI::App* cmd, const std::shared_ptr<GenerateOptions>& opt) {
  cmd->add_option("--users", opt->users, "number of simulated users")->check(in_range(1, 100000));
  cmd->add_option("--features", opt->features,
                  "paper (default): the paper's three features per row; rich: and the motion columns the rich inputs "
                  "read (force_base_*, velocity_command_*, path_direction_*)");
  cmd->add_option("--protocol", opt->protocol,
                  "a guided recording's protocol (YAML, e.g. ros/config/protocol.yaml): every user performs its steps "
                  "toward targets.candidates, changing intention where a step says so (the operator's own changes); "
                  "every row while touching (--samples is not used)");
  cmd->add_option("--first-user", opt->first_user,
                  "id of the first user (disjoint ids give disjoint users; --passive-stats: default 3000)")
      ->check(in_range(0, 1000000000))
      ->each([opt](const std::string&) { opt->first_user_given = true; });
  cmd->add_option("--seed", opt->seed, "seed of the population, scenarios and noise");
  cmd->add_option("--samples", opt->samples, "rows in total, split evenly over users and the four classes")
      ->check(in_range(1, 1e8));
  cmd->add_option("--rate", opt->rate, "rows per second of contact [Hz]")->check(in_range(0.1, 1000.0));
  cmd->add_option("--out", opt->out, "dataset CSV: force_norm,angle,distance,label,user,t");
  cmd->add_option("--config", opt->config, "YAML configuration (default: config/default.yaml)");
  cmd->add_option("--model", opt->model, "run this classifier in the loop (the robot then reacts as online)");
  cmd->add_flag("--passive-stats", opt->passive_stats,
                "instead: simulate the pick-and-place in passive mode and print force statistics");
  cmd->add_option("--compare", opt->compare, "with --passive-stats: a real force CSV (fx,fy,fz,force_norm) to compare");
  cmd->add_option("--compare-pose", opt->compare_pose, "with --passive-stats: a real pose CSV (x,y,z,...) to compare");
  cmd->add_option("--pose-dt", opt->pose_dt,
                  "with --compare-pose: the time between its rows [s] (passive_pose.csv: 0.026, docs/SIMULATION.md)")
      ->check(in_range(1e-4, 1.0));
  cmd->add_option("--trials", opt->trials, "with --passive-stats: trials per user")->check(in_range(1, 100));
  cmd->add_option("--plant", opt->plant, "with --passive-stats: mujoco (as the case study) or ideal")
      ->check(CLI::IsMember({"mujoco", "ideal"}));
  cmd->add_option("--compare-features", opt->compare_features,
                  "instead: compare the simulated features class by class with this recording (quantiles, KS)");
  cmd->add_option("--half", opt->half,
                  "with --compare-features: the half of each class's rows of the recording to compare "
                  "(first: the calibration half, second: the transfer half, all)")
      ->check(CLI::IsMember({"first", "second", "all"}));
  cmd->add_option("--data", opt->data,
                  "with --compare-features: compare this dataset CSV instead of generating one");
  cmd->add_option("--row-dt", opt->row_dt,
                  "with --compare-features: time between rows of a file without a t column [s]")
      ->check(in_range(1e-4, 1.0));
  cmd->add_option("--distance", opt->distance,
                  "the distance written to each row: controller (the controller's own, continuous) or lab (the lab "
                  "recorder's, to points along the path spaced ever more widely; docs/LEARNING.md)")
      ->check(CLI::IsMember({"controller", "lab"}));
  cmd->add_flag("--json", opt->json, "with --compare-features or --passive-stats: print JSON instead of tables");
  cmd->add_flag("--quiet", opt->quiet, "no progress bar");
}

// ---- --passive-stats -------------------------------------------------------------------------------

// The real force file's task window (first to last sample above 1 N).
std::vector<double> read_real_force(const std::string& path) {
  io::CsvSchema schema;
  schema.required = {"force_norm"};
  schema.optional = {"fx", "fy", "fz"};
  const auto table = io::read_csv(path, schema);
  const int c = table.column("force_norm");
  std::vector<double> f;
  for (const auto& row : table.rows) f.push_back(row[static_cast<std::size_t>(c)]);
  std::vector<double> window = sim::task_window(f);
  if (window.empty()) throw io::InputError(path, 0, 0, "no force_norm sample above 1 N: nothing to compare with");
  return window;
}

sim::MotionStats read_real_motion(const std::string& path, double pose_dt) {
  io::CsvSchema schema;
  schema.required = {"x", "y", "z"};
  schema.allow_extra = true;
  const auto table = io::read_csv(path, schema);
  const auto cx = static_cast<std::size_t>(table.column("x")), cy = static_cast<std::size_t>(table.column("y")),
             cz = static_cast<std::size_t>(table.column("z"));
  std::vector<Vec3> p;
  for (const auto& row : table.rows) p.emplace_back(row[cx], row[cy], row[cz]);
  return sim::motion_stats({p}, pose_dt);
}

// The real session the simulated one is compared with (each part optional).
struct RealSession {
  std::optional<sim::ForceStats> force;
  std::vector<double> force_window;
  std::optional<sim::MotionStats> motion;
};

nlohmann::json force_json(const sim::ForceStats& f) {
  return nlohmann::json{{"samples", f.samples}, {"mean", f.mean}, {"std", f.std}, {"max", f.max},
                        {"nonzero_mean", f.nonzero_mean}, {"zero_fraction", f.zero_fraction},
                        {"quantiles", f.quantiles}};
}

nlohmann::json motion_json(const sim::MotionStats& m) {
  return nlohmann::json{{"moves", m.moves}, {"task_time", m.task_time}, {"path_length", m.path_length},
                        {"dwell_fraction", m.dwell_fraction}, {"path_ratio_median", m.path_ratio_median},
                        {"path_ratio_mean", m.path_ratio_mean}, {"speed_quantiles", m.speed_quantiles},
                        {"speed_mean", m.speed_mean}, {"move_duration_median", m.move_duration_median},
                        {"submovements_per_move", m.submovements_per_move}, {"hesitations", m.hesitations},
                        {"dwell_per_stop", io::json_number(m.dwell_per_stop)},
                        {"rise_long_median", io::json_number(m.rise_long_median)},
                        {"rise_short_median", io::json_number(m.rise_short_median)},
                        {"speed_amplitude_exponent", io::json_number(m.speed_amplitude_exponent)},
                        {"peak_speed_at_reference", io::json_number(m.peak_speed_at_reference)}};
}

void print_passive_json(const sim::PassiveSession& session, const sim::PassiveSessionOptions& po,
                        const std::string& plant, const RealSession& real) {
  nlohmann::json j{{"simulated", {{"force", force_json(session.force)}, {"motion", motion_json(session.motion)},
                                  {"users", po.users}, {"first_user", po.first_user}, {"trials", po.trials},
                                  {"plant", plant}}},
                   {"speed_quantiles", sim::kSpeedQuantiles},
                   {"force_quantiles", sim::kReportQuantiles}};
  if (real.force) {
    j["real"]["force"] = force_json(*real.force);
    j["force_ks"] = sim::ks_statistic(session.force_norm, real.force_window);
  }
  if (real.motion) j["real"]["motion"] = motion_json(*real.motion);
  std::cout << j.dump(2) << "\n";
}

void print_force_table(const sim::PassiveSession& session, const sim::PassiveSessionOptions& po,
                       const std::string& plant, const RealSession& real) {
  std::printf("case study, passive mode: users %d..%d x %d trial(s), %s plant, %.0f s of task\n", po.first_user,
              po.first_user + po.users - 1, po.trials, plant.c_str(), session.duration);
  std::printf("force |F| [N], from the first to the last sample above 1 N of each session\n");
  std::printf("%-22s %8s %8s %8s %8s %12s %11s\n", "", "samples", "mean", "std", "max", "mean(F>0)", "zero");
  print_stats_row("simulated", session.force);
  if (real.force) {
    print_stats_row("real", *real.force);
    std::printf("%-22s %8s %+7.1f%% %+7.1f%% %+7.1f%% %+11.1f%%\n", "simulated vs real", "",
                100.0 * (session.force.mean / real.force->mean - 1.0),
                100.0 * (session.force.std / real.force->std - 1.0),
                100.0 * (session.force.max / real.force->max - 1.0),
                100.0 * (session.force.nonzero_mean / real.force->nonzero_mean - 1.0));
  }
  std::printf("%-22s", "quantiles [N]");
  for (double q : sim::kReportQuantiles) std::printf(" %6.0f%%", 100.0 * q);
  std::printf("\n");
  const auto quantile_row = [](const char* name, const sim::ForceStats& f) {
    std::printf("%-22s", name);
    for (double v : f.quantiles) std::printf(" %7.2f", v);
    std::printf("\n");
  };
  quantile_row("simulated", session.force);
  if (real.force) {
    quantile_row("real", *real.force);
    std::printf("two-sample KS statistic, simulated vs real force: %.3f\n",
                sim::ks_statistic(session.force_norm, real.force_window));
  }
}

// One row of the motion table: the simulated value, the real one and their difference.
void motion_row(const char* name, double sim_value, std::optional<double> real_value, const char* fmt) {
  const auto value = [fmt](double v) {
    if (std::isfinite(v)) std::printf(fmt, v);
    else std::printf("%10s", "-");
  };
  std::printf("%-28s ", name);
  value(sim_value);
  if (real_value) {
    std::printf("   ");
    value(*real_value);
    if (*real_value != 0.0 && std::isfinite(sim_value) && std::isfinite(*real_value))
      std::printf("   %+6.1f %%", 100.0 * (sim_value / *real_value - 1.0));
  }
  std::printf("\n");
}

void print_motion_table(const sim::MotionStats& m, const std::optional<sim::MotionStats>& real_motion, double pose_dt) {
  std::printf("\nmotion, cut into moves (docs/SIMULATION.md); real poses %.4f s apart\n", pose_dt);
  const auto real = [&](auto member) -> std::optional<double> {
    if (!real_motion) return std::nullopt;
    return static_cast<double>((*real_motion).*member);
  };
  const auto row = motion_row;
  std::printf("%-28s %10s   %10s\n", "", "simulated", real_motion ? "real" : "");
  row("moves", m.moves, real(&sim::MotionStats::moves), "%10.0f");
  row("task time [s]", m.task_time, real(&sim::MotionStats::task_time), "%10.1f");
  row("dwell fraction", m.dwell_fraction, real(&sim::MotionStats::dwell_fraction), "%10.3f");
  row("path / straight, median", m.path_ratio_median, real(&sim::MotionStats::path_ratio_median), "%10.3f");
  row("path / straight, mean", m.path_ratio_mean, real(&sim::MotionStats::path_ratio_mean), "%10.3f");
  row("speed mean [m/s]", m.speed_mean, real(&sim::MotionStats::speed_mean), "%10.3f");
  for (std::size_t q = 0; q < sim::kSpeedQuantiles.size(); ++q) {
    const std::string name = "speed q" + std::to_string(static_cast<int>(100 * sim::kSpeedQuantiles[q])) + " [m/s]";
    row(name.c_str(), m.speed_quantiles[q],
        real_motion ? std::optional<double>(real_motion->speed_quantiles[q]) : std::nullopt, "%10.3f");
  }
  row("move duration, median [s]", m.move_duration_median, real(&sim::MotionStats::move_duration_median), "%10.2f");
  row("sub-movements per move", m.submovements_per_move, real(&sim::MotionStats::submovements_per_move), "%10.2f");
  const auto per_move = [](const sim::MotionStats& s) { return s.moves ? double(s.hesitations) / s.moves : 0.0; };
  row("hesitations per move", per_move(m), real_motion ? std::optional<double>(per_move(*real_motion)) : std::nullopt,
      "%10.2f");
  row("dwell per stop [s]", m.dwell_per_stop, real(&sim::MotionStats::dwell_per_stop), "%10.2f");
  static_assert(sim::kLongMove == 0.5, "the labels below name the long-move threshold");
  row("rise, moves >= 0.5 m [m]", m.rise_long_median, real(&sim::MotionStats::rise_long_median), "%10.3f");
  row("rise, moves < 0.5 m [m]", m.rise_short_median, real(&sim::MotionStats::rise_short_median), "%10.3f");
  row("peak speed ~ length^k: k", m.speed_amplitude_exponent, real(&sim::MotionStats::speed_amplitude_exponent),
      "%10.2f");
  static_assert(sim::kReachReferenceLength == 0.5, "the label below names the reference length");
  row("  peak speed at 0.5 m [m/s]", m.peak_speed_at_reference, real(&sim::MotionStats::peak_speed_at_reference),
      "%10.3f");
}

int run_passive_stats(const GenerateOptions& opt, const io::ConfigDocument& doc, const ControllerConfig& config,
                      const sim::UserPopulation& population) {
  if (opt.distance != "controller") throw io::InputError("--distance", 0, 0, "not with --passive-stats (no dataset)");
  // Read the comparisons first so a bad file fails before the simulation runs.
  RealSession real;
  if (!opt.compare.empty()) {
    real.force_window = read_real_force(opt.compare);
    real.force = sim::force_stats(real.force_window);
  }
  if (!opt.compare_pose.empty()) real.motion = read_real_motion(opt.compare_pose, opt.pose_dt);
  sim::PassiveSessionOptions po;
  po.users = opt.users;
  if (opt.first_user_given) po.first_user = opt.first_user;
  po.trials = opt.trials;
  po.seed = static_cast<unsigned>(opt.seed);
  po.population_seed = opt.seed;
  po.sample_rate = opt.rate;
  po.mujoco = opt.plant == "mujoco";
  po.population = population;
  const auto session = sim::simulate_passive_session(config, sim::case_study_config(doc), po);
  if (opt.json) {
    print_passive_json(session, po, opt.plant, real);
    return 0;
  }
  print_force_table(session, po, opt.plant, real);
  print_motion_table(session.motion, real.motion, opt.pose_dt);
  return 0;
}

// ---- the dataset, and --compare-features -----------------------------------------------------------

void check_dataset_options(const GenerateOptions& opt) {
  if (opt.out.empty() && opt.compare_features.empty())
    throw io::InputError("--out", 0, 0, "required (the dataset CSV to write)");
  if (!opt.data.empty() && opt.compare_features.empty())
    throw io::InputError("--data", 0, 0, "only with --compare-features");
  if (!opt.data.empty() && !opt.out.empty())
    throw io::InputError("--out", 0, 0, "not with --data (nothing is generated)");
  if (!opt.data.empty() && opt.distance != "controller")
    throw io::InputError("--distance", 0, 0, "not with --data (nothing is generated)");
  if (opt.features != "paper" && opt.features != "rich")
    throw io::InputError("--features", 0, 0, "'" + opt.features + "': expected paper or rich");
  if (!opt.protocol.empty() && (!opt.data.empty() || !opt.compare_features.empty() || opt.distance != "controller"))
    throw io::InputError("--protocol", 0, 0, "not with --data, --compare-features or --distance lab");
}

sim::DatasetOptions dataset_options(const GenerateOptions& opt, const sim::UserPopulation& population) {
  sim::DatasetOptions o;
  o.users = opt.users;
  o.first_user = opt.first_user;
  o.seed = opt.seed;
  o.samples = opt.samples;
  o.sample_rate = opt.rate;
  o.population = population;
  o.distance = opt.distance == "lab" ? sim::DatasetOptions::Distance::Lab : sim::DatasetOptions::Distance::Controller;
  if (o.samples < static_cast<std::size_t>(o.users) * sim::kNumIntentions)
    throw io::InputError("--samples", 0, 0, "must be at least 4 per user (one per class)");
  return o;
}

void print_feature_comparison(const GenerateOptions& opt, const sim::DatasetOptions& o,
                              const std::vector<sim::LabelledRow>& reference,
                              const std::vector<sim::LabelledRow>& simulated) {
  const sim::Half half = opt.half == "first" ? sim::Half::First
                         : opt.half == "second" ? sim::Half::Second
                                                : sim::Half::All;
  // The classes both hold, in the recording's order.
  std::vector<std::string> labels;
  for (const auto& r : reference) {
    if (std::find(labels.begin(), labels.end(), r.label) != labels.end()) continue;
    if (std::any_of(simulated.begin(), simulated.end(), [&](const auto& s) { return s.label == r.label; }))
      labels.push_back(r.label);
  }
  if (labels.empty()) throw io::InputError(opt.compare_features, 0, 0, "shares no class label with the simulated data");
  const auto comparison =
      sim::compare_features(reference, sim::class_half(reference, half), simulated, labels, opt.row_dt);
  if (opt.json) {
    nlohmann::json j = comparison_json(comparison);
    j["reference"] = opt.compare_features;
    j["half"] = opt.half;
    j["simulated"] = opt.data.empty() ? nlohmann::json{{"users", o.users}, {"first_user", o.first_user},
                                                       {"seed", o.seed}, {"samples", o.samples},
                                                       {"distance", opt.distance}}
                                      : nlohmann::json(opt.data);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "features of " << (opt.data.empty() ? "the simulated users" : opt.data) << " against the "
              << opt.half << " half of each class's rows of " << opt.compare_features << "\n"
              << sim::format_comparison(comparison);
  }
}

// The protocol's steps as the simulated operator acts them; InputError for a class it cannot act.
std::vector<sim::ProtocolStepPlan> protocol_plan(const io::Protocol& protocol) {
  const auto intention_of = [&](const std::string& name) {
    for (const sim::Intention i : sim::kIntentions)
      if (sim::to_string(i) == name) return i;
    throw io::InputError(protocol.file, 0, 0, "the simulated operator cannot act '" + name +
                                                  "' (it acts accompany, opposite, coinciding, coinciding_deviation)");
  };
  std::vector<sim::ProtocolStepPlan> plan;
  for (const auto& s : protocol.steps) {
    sim::ProtocolStepPlan p;
    p.intention = intention_of(s.label);
    p.target = s.target;
    p.duration = s.duration;
    if (s.change_to) p.change_to = intention_of(*s.change_to);
    p.change_after = s.change_after;
    plan.push_back(p);
  }
  return plan;
}

void write_rows(std::ostream& out, const std::vector<sim::DatasetRow>& rows, bool motion) {
  out << learn::dataset_header(motion) << "\n";
  for (const auto& r : rows) {
    const std::string label(sim::to_string(r.label));
    if (motion)
      learn::write_dataset_row(out, r.features, label, r.user, r.t, r.force_base, r.velocity_command, r.path_direction);
    else
      learn::write_dataset_row(out, r.features, label, r.user, r.t);
  }
}

// Guided recordings (--protocol): every user performs the protocol's steps.
int run_protocol(const GenerateOptions& opt, const ControllerConfig& config, const sim::UserPopulation& population) {
  const bool motion = opt.features == "rich";
  std::vector<std::string> labels;
  for (const auto& [name, behaviour] : config.intention.behaviours) labels.push_back(name);
  const io::Protocol protocol =
      io::read_protocol(io::load_yaml(opt.protocol), labels, config.targets.candidates.size());
  const std::vector<sim::ProtocolStepPlan> plan = protocol_plan(protocol);
  std::optional<MlpModel> model;
  if (!opt.model.empty()) model = io::load_model(opt.model).model;
  sim::DatasetOptions o = dataset_options(opt, population);
  io::AtomicFile out(opt.out);
  learn::ProgressBar bar("generate", static_cast<std::size_t>(o.users), !opt.quiet);
  const auto rows = sim::generate_protocol_sessions(config, model, plan, protocol.max_velocity.value_or(0.0), o,
                                                    [&](std::size_t done, std::size_t total) {
                                                      bar.update(done, std::to_string(done) + "/" +
                                                                           std::to_string(total) + " users");
                                                    });
  bar.finish();
  write_rows(out.stream(), rows, motion);
  out.commit();
  std::cout << "wrote " << rows.size() << " rows of " << protocol.steps.size() << "-step sessions from users "
            << o.first_user << ".." << o.first_user + o.users - 1 << " (seed " << o.seed
            << (model ? ", classifier in the loop" : "") << ") to " << opt.out << "\n";
  return 0;
}

int run_dataset(const GenerateOptions& opt, const ControllerConfig& config, const sim::UserPopulation& population) {
  check_dataset_options(opt);
  if (!opt.protocol.empty()) return run_protocol(opt, config, population);
  const bool motion = opt.features == "rich";
  // Read the recording first so a bad file fails before the simulation runs.
  std::vector<sim::LabelledRow> reference;
  if (!opt.compare_features.empty()) reference = labelled_rows(learn::read_dataset(opt.compare_features));
  std::optional<MlpModel> model;
  if (!opt.model.empty()) model = io::load_model(opt.model).model;
  const sim::DatasetOptions o = dataset_options(opt, population);
  std::unique_ptr<io::AtomicFile> out;  // opened first: an unwritable path fails before the simulation
  if (!opt.out.empty()) out = std::make_unique<io::AtomicFile>(opt.out);
  std::vector<sim::LabelledRow> simulated;
  std::vector<sim::DatasetRow> rows;
  if (!opt.data.empty()) {
    simulated = labelled_rows(learn::read_dataset(opt.data));
  } else {
    learn::ProgressBar bar("generate", o.samples, !opt.quiet);
    rows = sim::generate_dataset(config, model, o, [&](std::size_t done, std::size_t total) {
      bar.update(done, std::to_string(done) + "/" + std::to_string(total) + " rows");
    });
    bar.finish();
    simulated = labelled_rows(rows);
  }
  if (!opt.compare_features.empty()) {
    print_feature_comparison(opt, o, reference, simulated);
    if (!out) return 0;
  }
  write_rows(out->stream(), rows, motion);
  out->commit();
  std::cout << "wrote " << rows.size() << " rows from users " << o.first_user << ".." << o.first_user + o.users - 1
            << " (seed " << o.seed << (model ? ", classifier in the loop" : "")
            << (o.distance == sim::DatasetOptions::Distance::Lab ? ", the lab's distance" : "") << ") to " << opt.out
            << "\n";
  return 0;
}

void add_generate(CLI::App& app, Run& run) {
  auto opt = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand("generate", "simulate users acting out each intention class; write a labelled dataset");
  declare_options(cmd, opt);
  cmd->callback([&run, opt] {
    run = [opt] {
      const auto doc = io::load_yaml(or_default(opt->config, "config/default.yaml"));
      const ControllerConfig config = io::controller_config(doc);
      const sim::UserPopulation population = sim::population_config(doc);
      if (opt->passive_stats) return run_passive_stats(*opt, doc, config, population);
      return run_dataset(*opt, config, population);
    };
  });
}

const Registrar registrar(20, add_generate);
}  // namespace

}  // namespace sharc::cli
