#include "io/recording.hpp"

#include "io/csv.hpp"
#include "io/error.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <regex>
#include <sstream>

namespace sharc::io {

const std::array<RecordingColumnInfo, kNumRecordingColumns>& recording_columns() noexcept {
  static const std::array<RecordingColumnInfo, kNumRecordingColumns> columns{{
#define SHARC_RECORDING_INFO(name, kind, unit, description) {#name, ColumnKind::kind, unit, description},
      SHARC_RECORDING_COLUMNS(SHARC_RECORDING_INFO)
#undef SHARC_RECORDING_INFO
  }};
  return columns;
}

void fill_row(const CycleRecord& c, RecordingRow& row) noexcept {
  using C = RecordingColumn;
  row[C::t] = c.t;
  row[C::cycle] = static_cast<double>(c.cycle);
  row[C::step] = c.step;
  row[C::label] = c.label;
  row[C::zero_force] = c.wrench_base.force.squaredNorm() == 0.0 ? 1.0 : 0.0;
  row[C::mode] = static_cast<double>(c.mode);
  row[C::behaviour] = static_cast<double>(c.behaviour);
  row[C::status] = static_cast<double>(c.status);
  const auto put3 = [&](C first, const Vec3& v) {
    for (std::size_t k = 0; k < 3; ++k) row.value[static_cast<std::size_t>(first) + k] = v[static_cast<Eigen::Index>(k)];
  };
  const auto put_pose = [&](C first, const Pose& p) {
    put3(first, p.position);
    const std::size_t q = static_cast<std::size_t>(first) + 3;
    row.value[q] = p.orientation.w();
    row.value[q + 1] = p.orientation.x();
    row.value[q + 2] = p.orientation.y();
    row.value[q + 3] = p.orientation.z();
  };
  put3(C::wrench_sensor_fx, c.wrench_sensor.force);
  put3(C::wrench_sensor_tx, c.wrench_sensor.torque);
  put3(C::wrench_base_fx, c.wrench_base.force);
  put3(C::wrench_base_tx, c.wrench_base.torque);
  put_pose(C::pose_measured_x, c.pose_measured_base);
  put_pose(C::pose_command_x, c.pose_command_base);
  put3(C::twist_command_vx, c.twist_command_base.linear);
  put3(C::twist_command_wx, c.twist_command_base.angular);
  put3(C::path_start_x, c.path_start_base);
  put3(C::path_goal_x, c.path_goal_base);
  row[C::force_norm] = c.features.force_norm;
  row[C::angle] = c.features.angle;
  row[C::distance] = c.features.distance;
}

namespace {

// Names of the enum-valued columns: the value is the enum's underlying number.
std::string_view enum_name(ColumnKind kind, int v) noexcept {
  switch (kind) {
    case ColumnKind::Mode: return to_string(static_cast<Mode>(v));
    case ColumnKind::Behaviour: return to_string(static_cast<Behaviour>(v));
    case ColumnKind::Status: return to_string(static_cast<Status>(v));
    default: return "unknown";
  }
}
// -1 if `name` is none of the kind's names.
int enum_value(ColumnKind kind, const std::string& name) noexcept {
  for (int v = 0; v < 32; ++v)
    if (enum_name(kind, v) == name) return v;
  return -1;
}

}  // namespace

std::string recording_header() {
  std::string h = std::string(kRecordingMagic) + "\n";
  for (std::size_t i = 0; i < kNumRecordingColumns; ++i) h += (i ? "," : "") + std::string(recording_columns()[i].name);
  return h + "\n";
}

std::size_t format_row(const RecordingRow& row, const std::vector<std::string>& labels, char* buf) noexcept {
  std::size_t at = 0;
  const auto room = [&] { return kMaxRecordingLine - at; };
  for (std::size_t i = 0; i < kNumRecordingColumns && room() > 64; ++i) {
    if (i) buf[at++] = ',';
    const RecordingColumnInfo& c = recording_columns()[i];
    const double v = row.value[i];
    int n = 0;
    if (c.kind == ColumnKind::Number) {
      // The time to the microsecond, the cycle and step exact, the rest to float precision.
      if (i == static_cast<std::size_t>(RecordingColumn::t)) n = std::snprintf(buf + at, room(), "%.6f", v);
      else n = std::snprintf(buf + at, room(), "%.9g", v);
    } else if (c.kind == ColumnKind::Label) {
      const auto k = static_cast<std::size_t>(v);
      const char* name = v >= 0.0 && k < labels.size() ? labels[k].c_str() : "unknown";
      n = std::snprintf(buf + at, room(), "%s", name);
    } else {
      const std::string_view name = enum_name(c.kind, static_cast<int>(v));
      n = std::snprintf(buf + at, room(), "%.*s", static_cast<int>(name.size()), name.data());
    }
    at += static_cast<std::size_t>(std::max(0, std::min<int>(n, static_cast<int>(room()) - 1)));
  }
  buf[at++] = '\n';
  return at;
}

std::string step_file_name(int step) {
  char name[32];
  std::snprintf(name, sizeof name, "step_%03d.csv", step);
  return name;
}

std::string manifest_text(const RecordingInfo& info, const std::vector<StepSummary>& steps) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kRecordingFormat;
  out << YAML::Key << "version" << YAML::Value << kRecordingVersion;
  out << YAML::Key << "rate" << YAML::Value << info.rate_hz;
  out << YAML::Key << "protocol" << YAML::Value << info.protocol;
  out << YAML::Key << "note" << YAML::Value << info.note;
  out << YAML::Key << "labels" << YAML::Value << YAML::Flow << info.labels;
  out << YAML::Key << "steps" << YAML::Value << YAML::BeginSeq;
  for (const StepSummary& s : steps) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "step" << YAML::Value << s.step;
    out << YAML::Key << "file" << YAML::Value << s.file;
    out << YAML::Key << "class" << YAML::Value << s.label;
    out << YAML::Key << "rows" << YAML::Value << s.rows;
    out << YAML::Key << "cycles" << YAML::Value << s.cycles;
    out << YAML::Key << "dropped" << YAML::Value << s.dropped;
    out << YAML::Key << "first_cycle" << YAML::Value << s.first_cycle;
    out << YAML::Key << "last_cycle" << YAML::Value << s.last_cycle;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

bool is_recording(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec) && std::filesystem::is_regular_file(path / kRecordingManifest, ec);
}

namespace {

void read_manifest(const std::filesystem::path& dir, Recording& rec) {
  const std::filesystem::path file = dir / kRecordingManifest;
  const std::string name = file.string();
  YAML::Node root;
  try {
    root = YAML::Load(read_text_file(file));
  } catch (const YAML::Exception& e) {
    throw InputError(name, e.mark.line + 1, e.mark.column + 1, e.msg);
  }
  const auto at = [&](const YAML::Node& n) { return n.Mark().is_null() ? 0L : static_cast<long>(n.Mark().line + 1); };
  if (!root.IsMap() || !root["format"] || root["format"].as<std::string>("") != kRecordingFormat)
    throw InputError(name, 1, 0, std::string("not a recording: expected `format: ") + kRecordingFormat + "`");
  const YAML::Node version = root["version"];
  if (!version || version.as<int>(-1) != kRecordingVersion)
    throw InputError(name, version ? at(version) : 0, 0,
                     "format version " + (version ? version.as<std::string>("?") : std::string("missing")) +
                         "; this sharc reads version " + std::to_string(kRecordingVersion));
  try {
    rec.info.rate_hz = root["rate"].as<double>(0.0);
    rec.info.protocol = root["protocol"].as<std::string>("");
    rec.info.note = root["note"].as<std::string>("");
    const YAML::Node labels = root["labels"];
    if (!labels || !labels.IsSequence() || labels.size() == 0)
      throw InputError(name, at(root), 0, "`labels` must list the recording's classes");
    for (const auto& l : labels) rec.info.labels.push_back(l.as<std::string>());
    if (const YAML::Node steps = root["steps"]; steps && steps.IsSequence()) {
      for (const auto& s : steps) {
        StepSummary sum;
        sum.step = s["step"].as<int>();
        sum.file = s["file"].as<std::string>();
        sum.label = s["class"].as<std::string>("");
        sum.rows = s["rows"].as<std::uint64_t>();
        sum.cycles = s["cycles"].as<std::uint64_t>();
        sum.dropped = s["dropped"].as<std::uint64_t>(0);
        sum.first_cycle = s["first_cycle"].as<std::uint64_t>(0);
        sum.last_cycle = s["last_cycle"].as<std::uint64_t>(0);
        rec.listed.push_back(sum);
      }
    }
  } catch (const YAML::Exception& e) {
    throw InputError(name, e.mark.line + 1, e.mark.column + 1, "bad value: " + e.msg);
  }
}

RecordedStep read_step(const std::filesystem::path& file, int step, const RecordingInfo& info) {
  const std::string name = file.string();
  const std::string text = read_text_file(file);
  if (text.rfind(kRecordingMagic, 0) != 0)
    throw InputError(name, 1, 1, std::string("not a step file of this format: expected '") + kRecordingMagic + "'");
  CsvSchema schema;
  for (const auto& c : recording_columns()) {
    schema.required.emplace_back(c.name);
    if (c.kind != ColumnKind::Number) schema.text_columns.emplace_back(c.name);
  }
  const CsvTable table = parse_csv(text, name, schema);
  RecordedStep s;
  s.file = name;
  s.step = step;
  s.line = table.line_of_row;
  s.rows.resize(table.rows.size());
  std::vector<int> col(kNumRecordingColumns), text_col(kNumRecordingColumns, -1);
  for (std::size_t i = 0; i < kNumRecordingColumns; ++i) col[i] = table.column(recording_columns()[i].name);
  {
    int k = 0;  // text cells are stored in header order of the text columns
    for (const auto& h : table.header) {
      for (std::size_t i = 0; i < kNumRecordingColumns; ++i)
        if (recording_columns()[i].kind != ColumnKind::Number && h == recording_columns()[i].name) text_col[i] = k++;
    }
  }
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const long line = table.line_of_row[r];
    for (std::size_t i = 0; i < kNumRecordingColumns; ++i) {
      const RecordingColumnInfo& c = recording_columns()[i];
      double& v = s.rows[r].value[i];
      if (c.kind == ColumnKind::Number) {
        v = table.rows[r][static_cast<std::size_t>(col[i])];
        continue;
      }
      const std::string& cell = table.text[r][static_cast<std::size_t>(text_col[i])];
      int code = -1;
      if (c.kind == ColumnKind::Label) {
        const auto it = std::find(info.labels.begin(), info.labels.end(), cell);
        if (it != info.labels.end()) code = static_cast<int>(it - info.labels.begin());
      } else {
        code = enum_value(c.kind, cell);
      }
      if (code < 0)
        throw InputError(name, line, 0, std::string(c.name) + " '" + cell + "' is not one of the " +
                                            (c.kind == ColumnKind::Label ? "recording's labels" : "known names"));
      v = code;
    }
    const RecordingRow& row = s.rows[r];
    if (row[RecordingColumn::step] != step)
      throw InputError(name, line, 0, "step " + std::to_string(row[RecordingColumn::step]) + " in the file of step " +
                                          std::to_string(step));
    if (r > 0 && !(row[RecordingColumn::t] > s.rows[r - 1][RecordingColumn::t]))
      throw InputError(name, line, 0, "t does not increase");
    const double z = row[RecordingColumn::zero_force];
    if (z != 0.0 && z != 1.0) throw InputError(name, line, 0, "zero_force must be 0 or 1");
  }
  if (s.rows.empty()) throw InputError(name, 0, 0, "no rows");
  return s;
}

}  // namespace

Recording read_recording(const std::filesystem::path& dir) {
  Recording rec;
  rec.dir = dir.string();
  if (!is_recording(dir))
    throw InputError(dir.string(), 0, 0, std::string("not a recording directory (no ") + kRecordingManifest + ")");
  read_manifest(dir, rec);
  // The completed steps are the step_NNN.csv files (a step is renamed into place once complete).
  const std::regex pattern("step_([0-9]+)\\.csv");
  std::vector<std::pair<int, std::filesystem::path>> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::smatch m;
    const std::string fname = e.path().filename().string();
    if (std::regex_match(fname, m, pattern)) files.emplace_back(std::stoi(m[1].str()), e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& [step, path] : files) {
    RecordedStep s = read_step(path, step, rec.info);
    // A step listed in the manifest must agree with it (a file completed just before a crash may not
    // be listed yet: it is complete all the same).
    for (const StepSummary& l : rec.listed) {
      if (l.step != step) continue;
      if (l.rows != s.rows.size())
        throw InputError(path.string(), 0, 0, "has " + std::to_string(s.rows.size()) + " rows; " +
                                                  kRecordingManifest + " lists " + std::to_string(l.rows));
    }
    rec.steps.push_back(std::move(s));
  }
  if (rec.steps.empty()) throw InputError(dir.string(), 0, 0, "no completed step (step_NNN.csv) in the recording");
  return rec;
}

}  // namespace sharc::io
