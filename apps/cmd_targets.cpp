// sharc targets: the places an operator kept going to, extracted from a recorded pose stream with the
// core's own dwell detector and store, written as the `targets:` block --config reads.
#include "commands.hpp"
#include "common.hpp"

#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/gnuplot.hpp"
#include "io/learned_targets_file.hpp"
#include "sharc/learned_targets.hpp"
#include "sharc/wrench.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <span>
#include <sstream>

namespace sharc::cli {

namespace {

struct Dwell {
  double t = 0.0;  //!< [s] the stop's start
  Vec3 position{Vec3::Zero()};
  int place = -1;  //!< the store's index right after the visit; -1: a pause passed through
};

// The stream's columns: the replay format (t,x,y,z,fx,fy,fz[,qx..qw]...), or a pose-only CSV
// (x,y,z[,q1..q4]) sampled at --dt.
io::CsvSchema pose_stream_schema() {
  io::CsvSchema s;
  s.required = {"x", "y", "z"};
  s.optional = {"t", "fx", "fy", "fz", "qx", "qy", "qz", "qw", "q1", "q2", "q3", "q4", "tx", "ty", "tz", "age"};
  s.groups = {{"fx", "fy", "fz"}, {"qx", "qy", "qz", "qw"}, {"q1", "q2", "q3", "q4"}, {"tx", "ty", "tz"}};
  return s;
}

struct TargetsOptions {
  std::string config, input, out, plot;
  double dt = 0.0;
  bool json = false;
};

// What the stream shows: every dwell (a stop left turning: a visit), the pauses passed through, the
// places the dwells make, and the stream's span.
struct Extraction {
  std::vector<Dwell> dwells;
  std::vector<Dwell> passes;
  LearnedTargetStore store;
  double seconds = 0.0;
  bool stop_not_left = false;  //!< the stream ends standing in a stop: not judged, no visit
};

// The stream's force at row `i` through the core's wrench preprocessing; `ok` false while it tares (the
// controller holds then: nothing counts). The orientation rotates the sensor's force into the base frame;
// which of q1..q4 is w is not recorded, so an unnamed quaternion is not used (the force's norm needs no
// frame).
double preprocessed_force(const io::CsvTable& table, std::size_t i, double dt, WrenchPreprocessor& wrench, bool& ok) {
  const auto& row = table.rows[i];
  const int cf = table.column("fx"), ctx = table.column("tx"), cq = table.column("qx");
  ok = true;
  if (cf < 0) return 0.0;
  const auto c = static_cast<std::size_t>(cf);
  Wrench w;
  w.force = Vec3(row[c], row[c + 1], row[c + 2]);
  if (ctx >= 0) {
    const auto k = static_cast<std::size_t>(ctx);
    w.torque = Vec3(row[k], row[k + 1], row[k + 2]);
  }
  Quat q = Quat::Identity();
  if (cq >= 0) {
    const auto k = static_cast<std::size_t>(cq);
    q = Quat(row[k + 3], row[k], row[k + 1], row[k + 2]);
    if (!(q.norm() > 0.5)) throw io::InputError(table.file, table.line_of_row[i], 0, "qx..qw is not a unit quaternion");
    q.normalize();
  }
  (void)wrench.update(dt, w, q);
  ok = !wrench.taring();
  return wrench.force_filtered_base().norm();
}

// Runs the core's dwell detector and store over the stream, row by row, as the controller would.
Extraction extract(const TargetsOptions& opt, const ControllerConfig& config, const io::CsvTable& table) {
  const int ct = table.column("t");
  if (ct < 0 && opt.dt <= 0.0) throw io::InputError(table.file, 1, 0, "no t column: give the sample interval with --dt");
  if (ct >= 0 && opt.dt > 0.0)
    throw io::InputError(table.file, 1, 0, "has a t column: --dt would contradict it (leave it out)");
  if (table.rows.size() < 2) throw io::InputError(table.file, 0, 0, "needs at least two rows");
  const int cx = table.column("x"), cy = table.column("y"), cz = table.column("z");
  WrenchPreprocessor wrench(config.wrench);
  DwellDetector detector(config.target_learning);
  Extraction e{{}, {}, LearnedTargetStore(config.target_learning), 0.0, false};
  double left_start = 0.0;  // [s] the start of the stop not yet left
  const double t0 = ct >= 0 ? table.rows[0][static_cast<std::size_t>(ct)] : 0.0;
  double t = t0;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    double dt = opt.dt;
    if (ct >= 0) {
      const double ti = row[static_cast<std::size_t>(ct)];
      if (i > 0 && !(ti > t)) throw io::InputError(table.file, table.line_of_row[i], 0, "t must increase strictly");
      dt = i > 0 ? ti - t : config.period;
      t = ti;
    } else if (i > 0) {
      t += dt;
    }
    const Vec3 p(row[static_cast<std::size_t>(cx)], row[static_cast<std::size_t>(cy)], row[static_cast<std::size_t>(cz)]);
    bool ok = true;
    const double force = preprocessed_force(table, i, dt, wrench, ok);
    const bool was_leaving = detector.leaving();
    const DwellEvents events = detector.update(dt, p, force, ok);
    if (events.visit)
      e.dwells.push_back(Dwell{left_start, events.left_position, e.store.record_dwell(events.left_position)});
    else if (events.left)
      e.passes.push_back(Dwell{left_start, events.left_position, -1});
    // A stop is reported dwell_time after it began; a second one before it is left is the same stop.
    if (events.stopped && (!was_leaving || events.left)) left_start = t - config.target_learning.dwell_time;
    if (ok && i > 0) e.store.advance(dt);
  }
  e.seconds = t - t0;
  e.stop_not_left = detector.leaving();
  return e;
}

// Nearest-neighbour spacing of the places, in the horizontal plane [m] (infinite for a lone place).
std::vector<double> place_spacing(std::span<const PlaceState> places) {
  std::vector<double> spacing;
  for (std::size_t i = 0; i < places.size(); ++i) {
    double nearest = INFINITY;
    for (std::size_t j = 0; j < places.size(); ++j)
      if (j != i) nearest = std::min(nearest, (places[i].position - places[j].position).head<2>().norm());
    spacing.push_back(nearest);
  }
  return spacing;
}

void print_json(const TargetsOptions& opt, const Extraction& e, const std::vector<double>& spacing) {
  nlohmann::json j;
  j["input"] = opt.input;
  j["seconds"] = e.seconds;
  j["dwells"] = nlohmann::json::array();
  for (const Dwell& d : e.dwells)
    j["dwells"].push_back({{"t", d.t}, {"position", {d.position.x(), d.position.y(), d.position.z()}}});
  j["passes"] = nlohmann::json::array();
  for (const Dwell& d : e.passes)
    j["passes"].push_back({{"t", d.t}, {"position", {d.position.x(), d.position.y(), d.position.z()}}});
  j["stop_not_left_at_end"] = e.stop_not_left;
  j["places"] = nlohmann::json::array();
  const auto places = e.store.places();
  for (std::size_t i = 0; i < places.size(); ++i) {
    const PlaceState& p = places[i];
    j["places"].push_back({{"position", {p.position.x(), p.position.y(), p.position.z()}},
                           {"visits", p.visits},
                           {"idle", p.idle},
                           {"confidence", p.confidence},
                           {"candidate", p.promoted},
                           {"nearest_place_xy", std::isfinite(spacing[i]) ? nlohmann::json(spacing[i]) : nlohmann::json()}});
  }
  std::cout << j.dump(2) << "\n";
}

void print_places(const TargetsOptions& opt, const Extraction& e, const std::vector<double>& spacing) {
  const auto places = e.store.places();
  std::cout << e.dwells.size() << " dwells (" << e.passes.size() << " more pauses passed through"
            << (e.stop_not_left ? "; the stream ends in a stop not yet left, not judged" : "") << "), " << places.size()
            << " places (" << e.store.num_candidates() << " candidates); wrote " << opt.out << "\n";
  for (std::size_t i = 0; i < places.size(); ++i)
    std::cout << "  " << std::fixed << std::setprecision(3) << "[" << places[i].position.x() << ", "
              << places[i].position.y() << ", " << places[i].position.z() << "]  visits " << places[i].visits
              << "  nearest place " << spacing[i] << " m" << (places[i].promoted ? "  candidate" : "") << "\n";
}

// The top view: the path (every 5th sample), a cross per dwell, a circle per place (red: a candidate).
void write_plot(const TargetsOptions& opt, const ControllerConfig& config, const io::CsvTable& table,
                const Extraction& e) {
  const std::filesystem::path png(opt.plot);
  const std::filesystem::path dir = png.parent_path().empty() ? "." : png.parent_path();
  const std::string stem = png.filename().string();
  const auto cx = static_cast<std::size_t>(table.column("x")), cy = static_cast<std::size_t>(table.column("y"));
  io::AtomicFile path(dir / (stem + ".path.dat"));
  path.stream() << "# x y [m] of every 5th sample\n";
  for (std::size_t i = 0; i < table.rows.size(); i += 5) path.stream() << table.rows[i][cx] << ' ' << table.rows[i][cy] << '\n';
  path.commit();
  io::AtomicFile stops(dir / (stem + ".dwells.dat"));
  stops.stream() << "# x y [m] of each dwell\n";
  for (const Dwell& d : e.dwells) stops.stream() << d.position.x() << ' ' << d.position.y() << '\n';
  stops.commit();
  io::AtomicFile passes(dir / (stem + ".passes.dat"));
  passes.stream() << "# x y [m] of each pause passed through\n";
  for (const Dwell& d : e.passes) passes.stream() << d.position.x() << ' ' << d.position.y() << '\n';
  passes.commit();
  io::AtomicFile places_file(dir / (stem + ".places.dat"));
  places_file.stream() << "# x y [m], visits, candidate (1/0)\n";
  for (const PlaceState& p : e.store.places())
    places_file.stream() << p.position.x() << ' ' << p.position.y() << ' ' << p.visits << ' ' << (p.promoted ? 1 : 0) << '\n';
  places_file.commit();
  const double r = config.target_learning.merge_radius;
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,800 font ',11'\nset output OUTPUT\n"
     << "set title 'Dwells and learned places, top view (" << e.dwells.size() << " dwells, " << e.store.places().size()
     << " places; label: visits)'\n"
     << "set xlabel 'x [m] (base frame)'\nset ylabel 'y [m] (base frame)'\nset size ratio -1\nset grid\n"
     << "set key outside bottom center vertical\n"
     << "plot '" << stem << ".path.dat' using 1:2 with lines lc rgb '#bbbbbb' title 'path', \\\n"
     << "     '" << stem << ".dwells.dat' using 1:2 with points pt 1 ps 1.5 lc rgb '#1f77b4' title 'dwell (a stop left turning)', \\\n"
     << "     '" << stem << ".passes.dat' using 1:2 with points pt 6 ps 1.2 lc rgb '#ff7f0e' title 'pause passed through (not a visit)', \\\n"
     << "     '" << stem << ".places.dat' using 1:($4 > 0 ? $2 : 1/0):(" << r
     << ") with circles lc rgb '#d62728' lw 2 title 'candidate (visited twice or more; circle: " << r
     << " m merge radius)', \\\n"
     << "     '" << stem << ".places.dat' using 1:($4 > 0 ? 1/0 : $2):(" << r
     << ") with circles lc rgb '#888888' dt 2 lw 1 title 'place visited once', \\\n"
     << "     '" << stem << ".places.dat' using ($1+0.015):($2+0.015):3 with labels left tc rgb '#d62728' notitle\n";
  io::plot_png(png, gp.str());
}

int run_targets(const TargetsOptions& opt) {
  const auto doc = io::load_yaml(or_default(opt.config, "config/default.yaml"));
  const ControllerConfig config = io::controller_config(doc);
  const io::CsvTable table = io::read_csv(opt.input, pose_stream_schema());
  const Extraction e = extract(opt, config, table);
  std::ostringstream comment;
  comment << "sharc targets --input " << opt.input << ": " << e.dwells.size() << " dwells, " << e.store.size()
          << " places, " << e.store.num_candidates() << " visited at least " << config.target_learning.promote_visits
          << " times (the candidates).\n"
          << "Load with --config; targets.source learned or both uses them.";
  io::save_learned_targets(opt.out, e.store, TargetSource::Learned, comment.str());
  const std::vector<double> spacing = place_spacing(e.store.places());
  if (opt.json) {
    print_json(opt, e, spacing);
  } else {
    print_places(opt, e, spacing);
  }
  if (!opt.plot.empty()) {
    write_plot(opt, config, table, e);
    if (!opt.json) std::cout << "wrote " << opt.plot << "\n";
  }
  return 0;
}

void add_targets(CLI::App& app, Run& run) {
  auto opt = std::make_shared<TargetsOptions>();
  CLI::App* cmd = app.add_subcommand("targets", "find the places an operator dwelt at in a recorded pose stream");
  cmd->add_option("--config", opt->config,
                  "YAML configuration: target_learning's thresholds, wrench's preprocessing (default: config/default.yaml)");
  cmd->add_option("--input", opt->input,
                  "pose stream CSV: the replay format t,x,y,z,fx,fy,fz[,qx,qy,qz,qw]..., or x,y,z[,q1..q4] with --dt")
      ->required();
  cmd->add_option("--dt", opt->dt, "sample interval [s] of a stream without a t column")->check(in_range(1e-6, 10.0));
  cmd->add_option("--out", opt->out, "the targets: block (YAML) to write")->required();
  cmd->add_option("--plot", opt->plot, "a top view of the path, the dwells and the places (PNG, gnuplot)");
  cmd->add_flag("--json", opt->json, "print the dwells and places as JSON");
  cmd->callback([&run, opt] { run = [opt] { return run_targets(*opt); }; });
}

const Registrar registrar(15, add_targets);
}  // namespace

}  // namespace sharc::cli
