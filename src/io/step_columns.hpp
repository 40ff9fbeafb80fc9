#pragma once
//! The columns of the replay table (`sharc replay --out`), one visitor of the Output table
//! (SHARC_OUTPUT_FIELDS): each field gives its columns in the table's order. `sharc replay` writes them
//! as CSV, the WebAssembly build's CoreController returns them by name (web/bindings.cpp). Header-only,
//! for the WebAssembly build, which compiles no other part of the replay.
//!
//! Column names: a scalar field is one column of its own name, a vector three, `<name>_x`, `_y`, `_z`,
//! except where kStepColumnNames names them; the features are force_norm, distance and angle, the
//! posteriors `p_<class>`, the candidates `belief_<i>`, the counters one column each by their names.

#include "sharc/controller.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace sharc::io {

//! A column's name: `base` followed by `suffix`, or by `index` when it is at least 0.
struct ColumnName {
  std::string_view base;
  std::string_view suffix{};
  long index = -1;

  [[nodiscard]] std::string text() const {
    return std::string(base) + (index >= 0 ? std::to_string(index) : std::string(suffix));
  }
};

//! Fields whose columns have names of their own: the pose, the twist and the force acted on, as the
//! stream's columns are named.
struct NamedColumns {
  std::string_view field;
  std::array<std::string_view, 7> columns;
};
inline constexpr NamedColumns kStepColumnNames[] = {
    {"pose_command", {"x", "y", "z", "qx", "qy", "qz", "qw"}},
    {"twist_command", {"vx", "vy", "vz", "wx", "wy", "wz", ""}},
    {"force_base", {"fx", "fy", "fz", "", "", "", ""}},
};

//! Output fields the replay table has no column for.
inline constexpr FieldExclusion kStepColumnExclusions[] = {
    {"num_classes", "the p_<class> columns count the classes"},
};

//! Hands each column of `o` to `sink(ColumnName, value)`, value a double, std::int64_t, std::uint64_t,
//! bool or std::string_view (an enum's name). `class_names` names the posteriors' columns (`num_classes`
//! of them are written, as many as the model has).
template <class Sink>
class StepColumns {
 public:
  StepColumns(const Output& o, const std::vector<std::string>& class_names, Sink& sink)
      : o_(o), class_names_(class_names), sink_(sink) {}

  //! Every column of the cycle, in order.
  void visit() {
    Output::visit_fields(o_, [&](const FieldInfo& info, const auto& value) {
      if (excluded(kStepColumnExclusions, info.name)) return;
      field_ = info.name;
      (*this)(value);
    });
  }

 private:
  [[nodiscard]] ColumnName named(std::size_t k, std::string_view axis) const {
    for (const NamedColumns& n : kStepColumnNames)
      if (n.field == field_) return {n.columns[k]};
    return {field_, axis};
  }
  void operator()(const Pose& p) {
    (*this)(p.position);
    const double q[] = {p.orientation.x(), p.orientation.y(), p.orientation.z(), p.orientation.w()};
    for (std::size_t k = 0; k < 4; ++k) sink_(named(3 + k, kQuaternionAxes[k]), q[k]);
  }
  void operator()(const Twist& t) {
    vector(t.linear, 0, "_x", "_y", "_z");
    vector(t.angular, 3, "_wx", "_wy", "_wz");
  }
  void operator()(const Vec3& v) { vector(v, 0, "_x", "_y", "_z"); }
  void operator()(const Features& f) {
    sink_(ColumnName{"force_norm"}, f.force_norm);
    sink_(ColumnName{"distance"}, f.distance);
    sink_(ColumnName{"angle"}, f.angle);
  }
  void operator()(const Posteriors& p) {
    for (std::size_t k = 0; k < o_.num_classes && k < class_names_.size(); ++k)
      sink_(ColumnName{"p_", class_names_[k]}, p[k]);
  }
  void operator()(std::span<const CandidateState> candidates) {
    for (std::size_t i = 0; i < candidates.size(); ++i)
      sink_(ColumnName{"belief_", {}, static_cast<long>(i)}, candidates[i].belief);
  }
  void operator()(const Counters& c) {
    Counters::visit_fields(c, [&](const FieldInfo& info, std::uint64_t n) { sink_(ColumnName{info.name}, n); });
  }
  void operator()(Behaviour b) { sink_(ColumnName{field_}, to_string(b)); }
  void operator()(Mode m) { sink_(ColumnName{field_}, to_string(m)); }
  void operator()(Status s) { sink_(ColumnName{field_}, to_string(s)); }
  void operator()(Latch l) { sink_(ColumnName{field_}, to_string(l)); }
  void operator()(int i) { sink_(ColumnName{field_}, static_cast<std::int64_t>(i)); }
  void operator()(double x) { sink_(ColumnName{field_}, x); }
  void operator()(bool b) { sink_(ColumnName{field_}, b); }
  void operator()(std::size_t n) { sink_(ColumnName{field_}, static_cast<std::uint64_t>(n)); }

  void vector(const Vec3& v, std::size_t first, std::string_view ax, std::string_view ay, std::string_view az) {
    sink_(named(first, ax), v.x());
    sink_(named(first + 1, ay), v.y());
    sink_(named(first + 2, az), v.z());
  }

  static constexpr std::string_view kQuaternionAxes[] = {"_qx", "_qy", "_qz", "_qw"};

  const Output& o_;
  const std::vector<std::string>& class_names_;
  Sink& sink_;
  std::string_view field_{};
};

//! Hands each column of `o` to `sink` (see StepColumns).
template <class Sink>
void visit_step_columns(const Output& o, const std::vector<std::string>& class_names, Sink&& sink) {
  StepColumns<std::remove_reference_t<Sink>>(o, class_names, sink).visit();
}

}  // namespace sharc::io
