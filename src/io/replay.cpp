#include "io/replay.hpp"

#include "io/error.hpp"
#include "io/step_columns.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

namespace sharc::io {

CsvSchema stream_schema() {
  CsvSchema s;
  s.required = {"t", "x", "y", "z", "fx", "fy", "fz"};
  s.optional = {"qx", "qy", "qz", "qw", "tx", "ty", "tz", "age"};
  s.groups = {{"qx", "qy", "qz", "qw"}, {"tx", "ty", "tz"}};
  return s;
}

namespace {
std::string number_text(double x) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}
}  // namespace

std::optional<StreamProblem> check_stream(const StreamView& s, bool require_finite) {
  const std::pair<const char*, const StreamColumn*> columns[] = {
      {"t", &s.t},   {"x", &s.x},   {"y", &s.y},   {"z", &s.z},   {"fx", &s.fx}, {"fy", &s.fy},
      {"fz", &s.fz}, {"qx", &s.qx}, {"qy", &s.qy}, {"qz", &s.qz}, {"qw", &s.qw}, {"tx", &s.tx},
      {"ty", &s.ty}, {"tz", &s.tz}, {"age", &s.age}};
  for (std::size_t i = 0; i < s.rows; ++i) {
    for (const auto& [name, column] : columns) {
      if (!require_finite && column != &s.t) continue;
      if (column->present() && !std::isfinite((*column)[i]))
        return StreamProblem{i, name, std::string(name) + " must be finite (is " + number_text((*column)[i]) + ")"};
    }
    if (i > 0 && !(s.t[i] > s.t[i - 1]))
      return StreamProblem{i, "t", "t must increase strictly (previous row has t = " + std::to_string(s.t[i - 1]) + ")"};
    if (s.qx.present()) {
      const double n = std::sqrt(s.qx[i] * s.qx[i] + s.qy[i] * s.qy[i] + s.qz[i] * s.qz[i] + s.qw[i] * s.qw[i]);
      if (std::abs(n - 1.0) > 1e-3)
        return StreamProblem{i, "", "quaternion qx,qy,qz,qw has norm " + std::to_string(n) + ", expected 1"};
    }
    if (s.age.present() && s.age[i] < 0.0) return StreamProblem{i, "age", "age must be >= 0"};
  }
  return std::nullopt;
}

StreamColumns stream_columns(const CsvTable& stream) {
  const char* names[] = {"t", "x", "y", "z", "fx", "fy", "fz", "qx", "qy", "qz", "qw", "tx", "ty", "tz", "age"};
  StreamColumns c;
  StreamView& v = c.view;
  StreamColumn* columns[] = {&v.t, &v.x, &v.y, &v.z, &v.fx, &v.fy, &v.fz, &v.qx,
                             &v.qy, &v.qz, &v.qw, &v.tx, &v.ty, &v.tz, &v.age};
  const std::size_t n = stream.rows.size();
  int index[std::size(names)];
  std::size_t present = 0;
  for (std::size_t k = 0; k < std::size(names); ++k) {
    index[k] = stream.column(names[k]);
    present += index[k] >= 0 ? 1 : 0;
  }
  c.values.resize(present * n);
  std::size_t block = 0;
  for (std::size_t k = 0; k < std::size(names); ++k) {
    if (index[k] < 0) continue;
    double* out = c.values.data() + block * n;
    for (std::size_t i = 0; i < n; ++i) out[i] = stream.rows[i][static_cast<std::size_t>(index[k])];
    *columns[k] = StreamColumn{out, 1};
    ++block;
  }
  v.rows = n;
  return c;
}

void validate_stream(const CsvTable& stream) {
  const StreamColumns columns = stream_columns(stream);
  if (const auto problem = check_stream(columns.view))
    throw InputError(stream.file, stream.line_of_row[problem->row], problem->column == "t" ? 1 : 0, problem->message);
}

namespace {
// The shortest text that reads back as the same double: a time stamped in epoch seconds keeps its
// milliseconds, and a replayed value can be compared to 1e-12 with another run.
struct Exact {
  double value;
};
std::ostream& operator<<(std::ostream& out, Exact x) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x.value);
  return out.write(buf, ec == std::errc() ? end - buf : 0);
}

// Writes the header's names.
struct HeaderSink {
  std::ostream& out;
  template <class Value>
  void operator()(const ColumnName& name, const Value&) {
    out << ',' << name.base;
    if (name.index >= 0)
      out << name.index;
    else
      out << name.suffix;
  }
};

// Writes a row's values.
struct RowSink {
  std::ostream& out;
  void operator()(const ColumnName&, double x) { out << ',' << Exact{x}; }
  void operator()(const ColumnName&, std::int64_t i) { out << ',' << i; }
  void operator()(const ColumnName&, std::uint64_t n) { out << ',' << n; }
  void operator()(const ColumnName&, bool b) { out << ',' << (b ? '1' : '0'); }
  void operator()(const ColumnName&, std::string_view text) { out << ',' << text; }
};
}  // namespace

void write_step_header(std::ostream& out, const std::vector<std::string>& class_names, std::size_t candidates) {
  // The names do not depend on the values: an Output with as many candidates as the replay has.
  const std::vector<CandidateState> states(candidates);
  Output o;
  o.num_classes = class_names.size();
  o.candidates = states;
  out << 't';
  visit_step_columns(o, class_names, HeaderSink{out});
  out << '\n';
}

void write_step_row(std::ostream& out, double t, const Output& o, const std::vector<std::string>& class_names) {
  out << Exact{t};
  visit_step_columns(o, class_names, RowSink{out});
  out << '\n';
}

ReplaySummary replay_into(Controller& controller, const StreamView& stream, PoseSource pose_source,
                          const ReplayColumns& o) {
  const std::size_t classes = o.num_classes;
  return replay_stream(controller, stream, pose_source, [&](std::size_t i, const Output& out) {
    const auto put3 = [i](double* dst, const Vec3& x) {
      dst[3 * i] = x.x();
      dst[3 * i + 1] = x.y();
      dst[3 * i + 2] = x.z();
    };
    o.t[i] = stream.t[i];
    put3(o.position, out.pose_command.position);
    const Quat& q = out.pose_command.orientation;
    o.orientation[4 * i] = q.x();
    o.orientation[4 * i + 1] = q.y();
    o.orientation[4 * i + 2] = q.z();
    o.orientation[4 * i + 3] = q.w();
    put3(o.velocity, out.twist_command.linear);
    put3(o.angular_velocity, out.twist_command.angular);
    put3(o.acceleration, out.acceleration_command);
    put3(o.force, out.force_base);
    put3(o.force_measured, out.force_measured_base);
    put3(o.x_target, out.x_target);
    o.force_norm[i] = out.features.force_norm;
    o.angle[i] = out.features.angle;
    o.distance[i] = out.features.distance;
    for (std::size_t k = 0; k < classes; ++k) o.posteriors[classes * i + k] = out.posteriors[k];
    for (std::size_t k = 0; k < o.num_candidates; ++k)
      o.belief[o.num_candidates * i + k] = k < out.candidates.size() ? out.candidates[k].belief : 0.0;
    o.guidance[i] = out.guidance;
    o.tracking_error[i] = out.tracking_error;
    o.release_elapsed[i] = out.release_elapsed;
    o.status[i] = static_cast<std::uint8_t>(out.status);
    o.mode[i] = static_cast<std::uint8_t>(out.mode);
    o.behaviour[i] = static_cast<std::uint8_t>(out.behaviour);
    o.latch[i] = static_cast<std::uint8_t>(out.latch);
    o.selected_target[i] = out.selected_target;
    o.reached_target[i] = out.reached_target;
    o.features_target[i] = out.features_target;
    o.saturated[i] = out.saturated;
    put3(o.desired_velocity, out.desired_velocity);
    put3(o.damping, out.damping);
    put3(o.mass, out.mass);
    o.tank_level[i] = out.tank_level;
    o.port_energy[i] = out.port_energy;
    o.tank_depleted[i] = out.tank_depleted;
  });
}

ReplaySummary replay(Controller& controller, const CsvTable& stream, std::ostream& out, PoseSource pose_source) {
  std::vector<std::string> classes;
  if (const auto* c = controller.intention().classifier()) classes = c->model().class_names;
  write_step_header(out, classes, controller.candidates().size());
  const StreamColumns columns = stream_columns(stream);
  return replay_stream(controller, columns.view, pose_source,
                       [&](std::size_t i, const Output& o) { write_step_row(out, columns.view.t[i], o, classes); });
}

ReplayBuffers::ReplayBuffers(std::size_t n, std::size_t classes, std::size_t candidates, bool touch)
    : doubles(new double[n * (9 + 3 * 10 + 4 + classes + candidates)]), codes(new std::uint8_t[n * 4]),
      indices(new std::int32_t[n * 3]), flags(new bool[2 * n]) {
  if (touch) {
    std::fill_n(doubles.get(), n * (9 + 3 * 10 + 4 + classes + candidates), 0.0);
    std::fill_n(codes.get(), n * 4, std::uint8_t{0});
    std::fill_n(indices.get(), n * 3, 0);
    std::fill_n(flags.get(), 2 * n, false);
  }
  double* d = doubles.get();
  ReplayColumns& o = columns;
  for (double** one : {&o.t, &o.force_norm, &o.angle, &o.distance, &o.guidance, &o.tracking_error, &o.release_elapsed,
                       &o.tank_level, &o.port_energy}) {
    *one = d;
    d += n;
  }
  for (double** three : {&o.position, &o.velocity, &o.angular_velocity, &o.acceleration, &o.force, &o.force_measured,
                         &o.x_target, &o.desired_velocity, &o.damping, &o.mass}) {
    *three = d;
    d += 3 * n;
  }
  o.orientation = d;
  d += 4 * n;
  o.posteriors = d;
  o.num_classes = classes;
  d += classes * n;
  o.belief = d;
  o.num_candidates = candidates;
  o.status = codes.get();
  o.mode = codes.get() + n;
  o.behaviour = codes.get() + 2 * n;
  o.latch = codes.get() + 3 * n;
  o.selected_target = indices.get();
  o.reached_target = indices.get() + n;
  o.features_target = indices.get() + 2 * n;
  o.saturated = flags.get();
  o.tank_depleted = flags.get() + n;
}

}  // namespace sharc::io
