#pragma once
//! The guided recording format (docs/LEARNING.md, "Recordings"): one directory per session,
//!   recording.yaml    format name and version, control rate, class list, the completed steps
//!   step_000.csv ...  one file per completed protocol step: one row per control cycle
//!   step_NNN.csv.part the step being recorded (renamed to step_NNN.csv once complete, after fsync)
//! so a crash loses at most the step in progress. Every column is declared once, in
//! SHARC_RECORDING_COLUMNS below: the writer's header, the reader's schema and the documentation's table
//! come from its rows.

#include "sharc/features.hpp"
#include "sharc/status.hpp"
#include "sharc/types.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace sharc::io {

inline constexpr const char* kRecordingFormat = "sharc-recording";
inline constexpr int kRecordingVersion = 1;
//! First line of every step file.
inline constexpr const char* kRecordingMagic = "# sharc-recording 1";
inline constexpr const char* kRecordingManifest = "recording.yaml";

enum class ColumnKind : std::uint8_t { Number, Label, Mode, Behaviour, Status };

// name, kind, unit, description. Poses are in the robot base frame unless the name says otherwise;
// quaternions w, x, y, z.
#define SHARC_RECORDING_COLUMNS(C)                                                                                  \
  C(t, Number, "s", "time since the recording started, the control loop's monotonic clock (its dt)")              \
  C(cycle, Number, "", "the node's control cycle number: consecutive within a step")                              \
  C(step, Number, "", "protocol step, 0-based")                                                                     \
  C(label, Label, "", "the class the operator performs: the step's, until the operator marks a change")          \
  C(zero_force, Number, "", "1: the force the controller acted on is zero (inside the deadband, or holding)")      \
  C(mode, Mode, "", "the controller's mode")                                                                        \
  C(behaviour, Behaviour, "", "the controller's online classification of `features`")                             \
  C(status, Status, "", "the cycle's status (anything but ok: holding)")                                           \
  C(wrench_sensor_fx, Number, "N", "raw F/T reading, sensor frame")                                                \
  C(wrench_sensor_fy, Number, "N", "")                                                                              \
  C(wrench_sensor_fz, Number, "N", "")                                                                              \
  C(wrench_sensor_tx, Number, "N m", "")                                                                            \
  C(wrench_sensor_ty, Number, "N m", "")                                                                            \
  C(wrench_sensor_tz, Number, "N m", "")                                                                            \
  C(wrench_base_fx, Number, "N", "compensated wrench the admittance acted on (bias, tool load, deadband removed)") \
  C(wrench_base_fy, Number, "N", "")                                                                                \
  C(wrench_base_fz, Number, "N", "")                                                                                \
  C(wrench_base_tx, Number, "N m", "")                                                                              \
  C(wrench_base_ty, Number, "N m", "")                                                                              \
  C(wrench_base_tz, Number, "N m", "")                                                                              \
  C(pose_measured_x, Number, "m", "measured tool pose")                                                             \
  C(pose_measured_y, Number, "m", "")                                                                               \
  C(pose_measured_z, Number, "m", "")                                                                               \
  C(pose_measured_qw, Number, "", "")                                                                               \
  C(pose_measured_qx, Number, "", "")                                                                               \
  C(pose_measured_qy, Number, "", "")                                                                               \
  C(pose_measured_qz, Number, "", "")                                                                               \
  C(pose_command_x, Number, "m", "commanded pose X_c")                                                              \
  C(pose_command_y, Number, "m", "")                                                                                \
  C(pose_command_z, Number, "m", "")                                                                                \
  C(pose_command_qw, Number, "", "")                                                                                \
  C(pose_command_qx, Number, "", "")                                                                                \
  C(pose_command_qy, Number, "", "")                                                                                \
  C(pose_command_qz, Number, "", "")                                                                                \
  C(twist_command_vx, Number, "m/s", "commanded twist X_c'")                                                        \
  C(twist_command_vy, Number, "m/s", "")                                                                            \
  C(twist_command_vz, Number, "m/s", "")                                                                            \
  C(twist_command_wx, Number, "rad/s", "")                                                                          \
  C(twist_command_wy, Number, "rad/s", "")                                                                          \
  C(twist_command_wz, Number, "rad/s", "")                                                                          \
  C(path_start_x, Number, "m", "the current path's start (the selected target's virtual path)")                     \
  C(path_start_y, Number, "m", "")                                                                                  \
  C(path_start_z, Number, "m", "")                                                                                  \
  C(path_goal_x, Number, "m", "the current path's goal; no path: start = goal = X_t")                             \
  C(path_goal_y, Number, "m", "")                                                                                   \
  C(path_goal_z, Number, "m", "")                                                                                   \
  C(force_norm, Number, "N", "the paper's features (Sec. 4), as the controller computed them this cycle")          \
  C(angle, Number, "rad", "")                                                                                       \
  C(distance, Number, "m", "")

enum class RecordingColumn : std::size_t {
#define SHARC_RECORDING_ENUM(name, kind, unit, description) name,
  SHARC_RECORDING_COLUMNS(SHARC_RECORDING_ENUM)
#undef SHARC_RECORDING_ENUM
};
inline constexpr std::size_t kNumRecordingColumns = 0
#define SHARC_RECORDING_COUNT(name, kind, unit, description) +1
    SHARC_RECORDING_COLUMNS(SHARC_RECORDING_COUNT)
#undef SHARC_RECORDING_COUNT
    ;

struct RecordingColumnInfo {
  const char* name;
  ColumnKind kind;
  const char* unit;
  const char* description;
};
//! The columns in file order.
[[nodiscard]] const std::array<RecordingColumnInfo, kNumRecordingColumns>& recording_columns() noexcept;

//! One control cycle as recorded: a fixed-size value (the control loop fills it without allocating).
//! Text columns hold their code: the label's index into the recording's class list, or the enum value.
struct RecordingRow {
  std::array<double, kNumRecordingColumns> value{};

  double& operator[](RecordingColumn c) noexcept { return value[static_cast<std::size_t>(c)]; }
  double operator[](RecordingColumn c) const noexcept { return value[static_cast<std::size_t>(c)]; }
};

//! What the control loop knows of a cycle, put into a row. noexcept, allocation-free.
struct CycleRecord {
  double t = 0.0;
  std::uint64_t cycle = 0;
  int step = 0;
  int label = 0;
  Mode mode = Mode::Idle;
  Behaviour behaviour = Behaviour::None;
  Status status = Status::Ok;
  Wrench wrench_sensor{};
  Wrench wrench_base{};
  Pose pose_measured_base{};
  Pose pose_command_base{};
  Twist twist_command_base{};
  Vec3 path_start_base{Vec3::Zero()};
  Vec3 path_goal_base{Vec3::Zero()};
  Features features{};
};
void fill_row(const CycleRecord& c, RecordingRow& row) noexcept;

//! The session's description, written to recording.yaml.
struct RecordingInfo {
  std::vector<std::string> labels;  //!< class list: row labels index it
  double rate_hz = 0.0;             //!< the control rate the rows were taken at
  std::string protocol;             //!< the protocol file the session followed
  std::string note;                 //!< free text (node, model)
};

//! One completed step as recording.yaml lists it.
struct StepSummary {
  int step = 0;
  std::string file;
  std::string label;         //!< the step's class
  std::uint64_t rows = 0;    //!< rows in the file
  std::uint64_t cycles = 0;  //!< control cycles the loop counted in the step
  std::uint64_t dropped = 0; //!< rows the loop could not queue (writer too slow): cycles - rows
  std::uint64_t first_cycle = 0, last_cycle = 0;
};

//! The header lines of a step file (magic, column names), with its newline.
[[nodiscard]] std::string recording_header();
//! Formats one row as a CSV line (with newline) into `buf` (at least kMaxRecordingLine bytes); returns
//! its length. Labels are named from `labels`. Allocation-free.
inline constexpr std::size_t kMaxRecordingLine = 4096;
std::size_t format_row(const RecordingRow& row, const std::vector<std::string>& labels, char* buf) noexcept;
//! recording.yaml's text.
[[nodiscard]] std::string manifest_text(const RecordingInfo& info, const std::vector<StepSummary>& steps);
//! "step_007.csv".
[[nodiscard]] std::string step_file_name(int step);

//! A recording as read back: the completed steps (step_*.csv, in step order), their rows checked
//! against the schema and recording.yaml. The partial step (.part) is not read.
struct RecordedStep {
  std::string file;
  int step = 0;
  std::vector<RecordingRow> rows;
  std::vector<long> line;  //!< source line of each row
};
struct Recording {
  std::string dir;
  RecordingInfo info;
  std::vector<StepSummary> listed;  //!< recording.yaml's steps
  std::vector<RecordedStep> steps;
};
//! Throws InputError naming the file (and line, column) for a missing or foreign manifest, another
//! format version, a bad cell, a step file that disagrees with the manifest, or no completed step.
[[nodiscard]] Recording read_recording(const std::filesystem::path& dir);
//! True if `path` is a recording directory (it holds recording.yaml).
[[nodiscard]] bool is_recording(const std::filesystem::path& path);

}  // namespace sharc::io
