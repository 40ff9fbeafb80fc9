#include "learn/dataset.hpp"

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/recording.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace sharc::learn {

const std::vector<std::string>& known_labels() {
  static const std::vector<std::string> labels{"accompany", "opposite", "coinciding", "coinciding_deviation",
                                               "opposite_deviation"};
  return labels;
}

std::vector<std::size_t> Dataset::class_counts() const {
  std::vector<std::size_t> counts(class_names.size(), 0);
  for (int c : y) ++counts[static_cast<std::size_t>(c)];
  return counts;
}

namespace {

// 1-based character column of field `field` (0-based) on line `line_no` of `text`: the CSV reader keeps
// lines, not cells, so value errors found after parsing locate their cell here.
long column_of_field(const std::string& text, const std::vector<std::size_t>& line_start, long line_no,
                     std::size_t field) {
  std::size_t pos = line_start[static_cast<std::size_t>(line_no - 1)];
  for (std::size_t k = 0; k < field; ++k) {
    const std::size_t comma = text.find(',', pos);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
  return static_cast<long>(pos - line_start[static_cast<std::size_t>(line_no - 1)]) + 1;
}

// What read_dataset() and make_dataset() check of every row, with the same messages.
struct RowProblem {
  const char* message = nullptr;
  int feature = 0;  //!< 0 force_norm, 1 angle, 2 distance
};
RowProblem check_features(double force, double angle, double dist) {
  constexpr double kAngleTolerance = 1e-6;  // written with finite precision
  if (force < 0.0) return {"force_norm must be >= 0 [N]", 0};
  if (angle < 0.0 || angle > std::numbers::pi + kAngleTolerance) return {"angle must be in [0, pi] [rad]", 1};
  if (dist < 0.0) return {"distance must be >= 0 [m]", 2};
  return {};
}

constexpr const char* kBadUser = "user must be a non-negative integer id";
bool valid_user(double u) { return u >= 0.0 && u == std::floor(u) && u <= 1e9; }

std::string too_many_classes(const std::string& label) {
  return "label '" + label + "' is class number " + std::to_string(kMaxClasses + 1) + "; at most " +
         std::to_string(kMaxClasses) + " classes are supported";
}

int class_index(const std::vector<std::string>& class_names, const std::string& label) {
  const auto it = std::find(class_names.begin(), class_names.end(), label);
  return it == class_names.end() ? -1 : static_cast<int>(it - class_names.begin());
}

std::string not_a_class(const std::vector<std::string>& class_names, const std::string& label) {
  std::string list;
  for (const auto& c : class_names) list += (list.empty() ? "" : ", ") + c;
  return "label '" + label + "' is not a class of the model (" + list + ")";
}

// The class list of `n` labels: the known ones in canonical order, then the others in order of first
// appearance. `too_many`: the row whose label would be class kMaxClasses + 1, else n.
template <class Label>
std::vector<std::string> class_list(std::size_t n, Label&& label, std::size_t& too_many) {
  std::vector<std::string> seen, names;
  too_many = n;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& l = label(i);
    if (std::find(seen.begin(), seen.end(), l) == seen.end()) {
      if (seen.size() == kMaxClasses) {
        too_many = i;
        return {};
      }
      seen.push_back(l);
    }
  }
  for (const auto& k : known_labels())
    if (std::find(seen.begin(), seen.end(), k) != seen.end()) names.push_back(k);
  for (const auto& s : seen)
    if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(s);
  return names;
}

// The motion columns' indices in `table` (all -1 without them); InputError when only some are there.
std::array<int, kMotionColumns.size()> motion_columns(const io::CsvTable& table, const std::string& name) {
  std::array<int, kMotionColumns.size()> c{};
  std::string missing;
  std::size_t found = 0;
  for (std::size_t k = 0; k < kMotionColumns.size(); ++k) {
    c[k] = table.column(kMotionColumns[k]);
    found += c[k] >= 0 ? 1 : 0;
    if (c[k] < 0) missing += (missing.empty() ? "" : ", ") + std::string(kMotionColumns[k]);
  }
  if (found > 0 && found < kMotionColumns.size())
    throw io::InputError(name, 1, 1, "has some of the motion columns but not " + missing + " (all or none)");
  return c;
}

}  // namespace

std::vector<std::string> class_names_of(const std::vector<std::string>& labels) {
  std::size_t too_many = 0;
  auto names = class_list(labels.size(), [&](std::size_t i) -> const std::string& { return labels[i]; }, too_many);
  if (too_many < labels.size())
    throw std::invalid_argument("row " + std::to_string(too_many) + ": " + too_many_classes(labels[too_many]));
  return names;
}

Dataset parse_dataset(const std::string& text, const std::string& name, const std::vector<std::string>* classes) {
  io::CsvSchema schema;
  schema.required = {"force_norm", "angle", "distance", "label"};
  schema.optional = {"user", "t"};
  for (const char* c : kMotionColumns) schema.optional.emplace_back(c);
  schema.text_columns = {"label"};
  const io::CsvTable table = io::parse_csv(text, name, schema);

  std::vector<std::size_t> line_start{0};
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') line_start.push_back(i + 1);
  const auto fail = [&](std::size_t row, int column, const std::string& message) {
    const long line = table.line_of_row[row];
    throw io::InputError(name, line, column_of_field(text, line_start, line, static_cast<std::size_t>(column)),
                         message);
  };

  const int c_force = table.column("force_norm");
  const int c_angle = table.column("angle");
  const int c_dist = table.column("distance");
  const int c_label = table.column("label");
  const int c_user = table.column("user");
  const int c_t = table.column("t");
  // Text cells are stored per row in header order of the text columns; "label" is the only one.
  const std::size_t n = table.rows.size();

  Dataset d;
  d.file = name;
  d.x.resize(static_cast<Eigen::Index>(n), 3);
  d.y.resize(n);
  d.line = table.line_of_row;
  if (c_user >= 0) d.user.resize(n);
  if (c_t >= 0) d.t.resize(n);
  const std::array<int, kMotionColumns.size()> c_motion = motion_columns(table, name);
  const bool motion_found = c_motion[0] >= 0;
  if (motion_found) d.motion.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(kMotionColumns.size()));

  // Class list: given, or the labels seen, in canonical order first.
  if (classes == nullptr) {
    std::size_t too_many = 0;
    d.class_names = class_list(
        n, [&](std::size_t i) -> const std::string& { return table.text[i][0]; }, too_many);
    if (too_many < n) fail(too_many, c_label, too_many_classes(table.text[too_many][0]));
  } else {
    d.class_names = *classes;
  }

  for (std::size_t i = 0; i < n; ++i) {
    const auto& row = table.rows[i];
    const double force = row[static_cast<std::size_t>(c_force)];
    const double angle = row[static_cast<std::size_t>(c_angle)];
    const double dist = row[static_cast<std::size_t>(c_dist)];
    if (const RowProblem p = check_features(force, angle, dist); p.message)
      fail(i, p.feature == 0 ? c_force : p.feature == 1 ? c_angle : c_dist, p.message);
    const auto ii = static_cast<Eigen::Index>(i);
    d.x(ii, 0) = force;
    d.x(ii, 1) = std::min(angle, std::numbers::pi);
    d.x(ii, 2) = dist;
    const std::string& label = table.text[i][0];
    const int k = class_index(d.class_names, label);
    if (k < 0) fail(i, c_label, not_a_class(d.class_names, label));
    d.y[i] = k;
    if (c_user >= 0) {
      const double u = row[static_cast<std::size_t>(c_user)];
      if (!valid_user(u)) fail(i, c_user, kBadUser);
      d.user[i] = static_cast<int>(u);
    }
    if (c_t >= 0) d.t[i] = row[static_cast<std::size_t>(c_t)];
    if (motion_found)
      for (std::size_t m = 0; m < kMotionColumns.size(); ++m)
        d.motion(ii, static_cast<Eigen::Index>(m)) = row[static_cast<std::size_t>(c_motion[m])];
  }
  return d;
}

Dataset make_dataset(const Eigen::MatrixXd& x, const std::vector<std::string>& labels, const std::vector<double>& user,
                     const std::vector<double>& t, const std::vector<std::string>* classes) {
  const std::size_t n = labels.size();
  const auto fail = [](std::size_t row, const std::string& what) {
    throw std::invalid_argument("row " + std::to_string(row) + ": " + what);
  };
  if (x.cols() != 3 || static_cast<std::size_t>(x.rows()) != n)
    throw std::invalid_argument("features must be n x 3 (force_norm, angle, distance) with one label per row; got " +
                                std::to_string(x.rows()) + " x " + std::to_string(x.cols()) + " and " +
                                std::to_string(n) + " labels");
  if (n == 0) throw std::invalid_argument("no rows");
  if (!user.empty() && user.size() != n)
    throw std::invalid_argument("user has " + std::to_string(user.size()) + " values for " + std::to_string(n) + " rows");
  if (!t.empty() && t.size() != n)
    throw std::invalid_argument("t has " + std::to_string(t.size()) + " values for " + std::to_string(n) + " rows");
  Dataset d;
  d.file = "<arrays>";
  if (classes == nullptr) {
    std::size_t too_many = 0;
    d.class_names = class_list(n, [&](std::size_t i) -> const std::string& { return labels[i]; }, too_many);
    if (too_many < n) fail(too_many, too_many_classes(labels[too_many]));
  } else {
    d.class_names = *classes;
  }
  d.x.resize(static_cast<Eigen::Index>(n), 3);
  d.y.resize(n);
  d.line.resize(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    const double force = x(ii, 0), angle = x(ii, 1), dist = x(ii, 2);
    if (!(std::isfinite(force) && std::isfinite(angle) && std::isfinite(dist)))
      fail(i, "features must be finite (force_norm " + std::to_string(force) + ", angle " + std::to_string(angle) +
                  ", distance " + std::to_string(dist) + ")");
    if (const RowProblem p = check_features(force, angle, dist); p.message) fail(i, p.message);
    d.x(ii, 0) = force;
    d.x(ii, 1) = std::min(angle, std::numbers::pi);
    d.x(ii, 2) = dist;
    const int k = class_index(d.class_names, labels[i]);
    if (k < 0) fail(i, not_a_class(d.class_names, labels[i]));
    d.y[i] = k;
  }
  for (std::size_t i = 0; i < user.size(); ++i) {
    if (!valid_user(user[i])) fail(i, kBadUser);
    d.user.push_back(static_cast<int>(user[i]));
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) fail(i, "t must be finite");
  }
  d.t = t;
  return d;
}

namespace {
Dataset dataset_of_recording(const io::Recording& rec, const std::vector<std::string>* classes) {
  using C = io::RecordingColumn;
  std::vector<std::string> labels;
  std::vector<double> t;
  std::vector<long> line;
  std::vector<std::array<double, 3>> x;
  std::vector<std::array<double, kMotionColumns.size()>> motion;
  std::vector<const io::RecordedStep*> step_of;
  for (const io::RecordedStep& s : rec.steps) {
    for (std::size_t r = 0; r < s.rows.size(); ++r) {
      const io::RecordingRow& row = s.rows[r];
      // The velocity the controller classified with is the command of the cycle before (the row
      // before: one row per control cycle); a step's first row has only its own.
      const io::RecordingRow& before = s.rows[r > 0 ? r - 1 : r];
      const std::string& label = rec.info.labels[static_cast<std::size_t>(row[C::label])];
      // The rows the operator acted in, as the generator and the lab's recorder take them: a zero force
      // says nothing of opposing or coinciding; under accompany it is the class itself (touching
      // without contributing).
      if (row[C::zero_force] != 0.0 && label != "accompany") continue;
      labels.push_back(label);
      t.push_back(row[C::t]);
      line.push_back(s.line[r]);
      x.push_back({row[C::force_norm], row[C::angle], row[C::distance]});
      motion.push_back({row[C::wrench_base_fx], row[C::wrench_base_fy], row[C::wrench_base_fz],
                        before[C::twist_command_vx], before[C::twist_command_vy], before[C::twist_command_vz],
                        row[C::path_goal_x] - row[C::path_start_x], row[C::path_goal_y] - row[C::path_start_y],
                        row[C::path_goal_z] - row[C::path_start_z]});
      step_of.push_back(&s);
    }
  }
  if (labels.empty()) throw io::InputError(rec.dir, 0, 0, "no rows with a force (every row is zero_force)");
  Eigen::MatrixXd features(static_cast<Eigen::Index>(x.size()), 3);
  for (std::size_t i = 0; i < x.size(); ++i)
    for (Eigen::Index k = 0; k < 3; ++k) features(static_cast<Eigen::Index>(i), k) = x[i][static_cast<std::size_t>(k)];
  try {
    Dataset d = make_dataset(features, labels, {}, t, classes);
    d.file = rec.dir;
    d.line = line;
    d.motion.resize(static_cast<Eigen::Index>(motion.size()), static_cast<Eigen::Index>(kMotionColumns.size()));
    for (std::size_t i = 0; i < motion.size(); ++i)
      for (std::size_t k = 0; k < kMotionColumns.size(); ++k)
        d.motion(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = motion[i][k];
    return d;
  } catch (const std::invalid_argument& e) {
    // "row i: ...": name the step file and line instead.
    const std::string what = e.what();
    std::size_t i = 0;
    if (what.rfind("row ", 0) == 0) i = std::stoul(what.substr(4));
    const std::size_t colon = what.find(": ");
    throw io::InputError(i < step_of.size() ? step_of[i]->file : rec.dir, i < line.size() ? line[i] : 0, 0,
                         colon == std::string::npos ? what : what.substr(colon + 2));
  }
}

}  // namespace

Dataset read_dataset(const std::filesystem::path& path, const std::vector<std::string>* classes) {
  if (io::is_recording(path)) return dataset_of_recording(io::read_recording(path), classes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::InputError(path.string(), 0, 0, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (ss.str().rfind(io::kRecordingMagic, 0) == 0)
    throw io::InputError(path.string(), 1, 1, "a step file of a recording: give the recording's directory");
  return parse_dataset(ss.str(), path.string(), classes);
}

Dataset concatenate(const std::vector<Dataset>& parts) {
  if (parts.empty()) return Dataset{};
  if (parts.size() == 1) return parts.front();
  Dataset d;
  std::vector<std::string> seen;
  for (const auto& p : parts)
    for (const auto& c : p.class_names)
      if (std::find(seen.begin(), seen.end(), c) == seen.end()) seen.push_back(c);
  for (const auto& k : known_labels())
    if (std::find(seen.begin(), seen.end(), k) != seen.end()) d.class_names.push_back(k);
  for (const auto& s : seen)
    if (std::find(d.class_names.begin(), d.class_names.end(), s) == d.class_names.end()) d.class_names.push_back(s);
  if (d.class_names.size() > kMaxClasses)
    throw io::InputError(parts.back().file, 0, 0, "together the datasets have more than " +
                                                      std::to_string(kMaxClasses) + " classes");
  Eigen::Index rows = 0;
  for (const auto& p : parts) rows += p.x.rows();
  d.x.resize(rows, 3);
  const bool users = std::all_of(parts.begin(), parts.end(), [](const Dataset& p) { return p.has_user(); });
  const bool times = std::all_of(parts.begin(), parts.end(), [](const Dataset& p) { return p.has_time(); });
  const bool motion = std::all_of(parts.begin(), parts.end(), [](const Dataset& p) { return p.has_motion(); });
  if (motion) d.motion.resize(rows, static_cast<Eigen::Index>(kMotionColumns.size()));
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    d.file += (d.file.empty() ? "" : "+") + p.file;
    d.x.middleRows(at, p.x.rows()) = p.x;
    if (motion) d.motion.middleRows(at, p.x.rows()) = p.motion;
    at += p.x.rows();
    for (int y : p.y) {
      const auto& name = p.class_names[static_cast<std::size_t>(y)];
      d.y.push_back(static_cast<int>(std::find(d.class_names.begin(), d.class_names.end(), name) - d.class_names.begin()));
    }
    d.line.insert(d.line.end(), p.line.begin(), p.line.end());
    if (users) d.user.insert(d.user.end(), p.user.begin(), p.user.end());
    if (times) d.t.insert(d.t.end(), p.t.begin(), p.t.end());
  }
  return d;
}

Dataset subset(const Dataset& data, const std::vector<std::size_t>& rows) {
  Dataset d;
  d.file = data.file;
  d.class_names = data.class_names;
  d.x.resize(static_cast<Eigen::Index>(rows.size()), data.x.cols());
  d.y.reserve(rows.size());
  d.line.reserve(rows.size());
  if (data.has_motion()) d.motion.resize(static_cast<Eigen::Index>(rows.size()), data.motion.cols());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t i = rows[k];
    d.x.row(static_cast<Eigen::Index>(k)) = data.x.row(static_cast<Eigen::Index>(i));
    if (data.has_motion()) d.motion.row(static_cast<Eigen::Index>(k)) = data.motion.row(static_cast<Eigen::Index>(i));
    d.y.push_back(data.y[i]);
    d.line.push_back(data.line[i]);
    if (data.has_user()) d.user.push_back(data.user[i]);
    if (data.has_time()) d.t.push_back(data.t[i]);
  }
  return d;
}

void write_dataset_row(std::ostream& out, const Features& f, const std::string& label, int user, double t) {
  // %.9g keeps the features exact to float precision; t to the microsecond.
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,", f.force_norm, f.angle, f.distance);
  out << buf << label;
  std::snprintf(buf, sizeof buf, ",%d,%.6f\n", user, t);
  out << buf;
}

std::string dataset_header(bool motion) {
  std::string h = kDatasetHeader;
  if (motion)
    for (const char* c : kMotionColumns) h += std::string(",") + c;
  return h;
}

void write_dataset_row(std::ostream& out, const Features& f, const std::string& label, int user, double t,
                       const Vec3& force_base, const Vec3& velocity_command, const Vec3& path_direction) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,", f.force_norm, f.angle, f.distance);
  out << buf << label;
  std::snprintf(buf, sizeof buf, ",%d,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", user, t, force_base.x(),
                force_base.y(), force_base.z(), velocity_command.x(), velocity_command.y(), velocity_command.z(),
                path_direction.x(), path_direction.y(), path_direction.z());
  out << buf;
}

std::string file_fingerprint(const std::filesystem::path& path) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto fold = [&h](const char* bytes, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(bytes[i]);
      h *= 0x100000001b3ULL;
    }
  };
  const auto fold_file = [&fold](const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    char buf[1 << 16];
    while (in) {
      in.read(buf, sizeof buf);
      fold(buf, static_cast<std::size_t>(in.gcount()));
    }
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    // A recording: its files in name order, each name then its bytes; a step still being written
    // (.part) is no part of the data read.
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(path, ec))
      if (e.is_regular_file() && e.path().extension() != ".part") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const std::string name = f.filename().string();
      fold(name.data(), name.size() + 1);  // with its terminator: names and bytes cannot run together
      fold_file(f);
    }
  } else {
    fold_file(path);
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace sharc::learn
