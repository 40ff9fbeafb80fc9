#pragma once
//! Replay: runs the controller over a recorded sensor stream and tabulates every cycle. One loop
//! (replay_stream) serves every front end: `sharc replay` feeds it a CSV table and writes text rows, the
//! Python binding feeds it numpy columns and writes arrays.

#include "io/csv.hpp"
#include "sharc/controller.hpp"
#include "sharc/mode_changes.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

namespace sharc::io {

//! Schema of a stream: t,x,y,z,fx,fy,fz; optional qx,qy,qz,qw (measured orientation) and tx,ty,tz
//! (sensor torque), and `age` (sample age [s]).
[[nodiscard]] CsvSchema stream_schema();

//! One column of a stream in memory: value i at data[i * stride] (stride in doubles). Empty (data null)
//! for an optional column the stream does not have.
struct StreamColumn {
  const double* data = nullptr;
  std::ptrdiff_t stride = 1;

  [[nodiscard]] double operator[](std::size_t i) const noexcept {
    return data[static_cast<std::ptrdiff_t>(i) * stride];
  }
  [[nodiscard]] bool present() const noexcept { return data != nullptr; }
};

//! A stream as columns, named as in stream_schema(). t, x..z and fx..fz are required; the quaternion
//! and the torque come as groups (all of a group or none).
struct StreamView {
  std::size_t rows = 0;
  StreamColumn t, x, y, z, fx, fy, fz;
  StreamColumn qx, qy, qz, qw;
  StreamColumn tx, ty, tz;
  StreamColumn age;
};

//! A row of a stream that cannot be replayed, and why ("t must increase strictly ...").
struct StreamProblem {
  std::size_t row = 0;
  std::string column;  //!< the offending column's name; empty when the row as a whole is wrong
  std::string message;
};

//! What the schema cannot check: finite values, strictly increasing t, unit quaternions, age >= 0.
//! Returns the first problem, or nothing. With `require_finite` false only t must be finite: the other
//! values reach the controller as they are (which holds on a non-finite one: Status::InvalidInput).
[[nodiscard]] std::optional<StreamProblem> check_stream(const StreamView& stream, bool require_finite = true);

//! A CSV table's stream columns, copied out of its rows into one block that `view` points into.
struct StreamColumns {
  std::vector<double> values;
  StreamView view;

  StreamColumns() = default;
  StreamColumns(StreamColumns&&) noexcept = default;  // the block moves with its views
  StreamColumns& operator=(StreamColumns&&) noexcept = default;
  StreamColumns(const StreamColumns&) = delete;
  StreamColumns& operator=(const StreamColumns&) = delete;
};
//! The columns of a CSV table read with stream_schema().
[[nodiscard]] StreamColumns stream_columns(const CsvTable& stream);

//! check_stream() on a CSV table; the problem becomes InputError at the row's line.
void validate_stream(const CsvTable& stream);

//! Header of the per-step result table (t, then the columns of io/step_columns.hpp) for a model with
//! `class_names` and `candidates` candidate targets (one belief column each).
void write_step_header(std::ostream& out, const std::vector<std::string>& class_names, std::size_t candidates);
//! One row of that table (the candidates as many as in the header: replay does not change them).
void write_step_row(std::ostream& out, double t, const Output& o, const std::vector<std::string>& class_names);

struct ReplaySummary {
  std::size_t rows = 0;
  std::size_t rows_not_ok = 0;
  std::size_t mode_switches = 0;  //!< changes of Output::mode between consecutive cycles
  double seconds = 0.0;           //!< the stream's duration (last t - first t)
  Counters counters{};
  ModeChangeCounter mode_changes;  //!< the same changes, per cause
};

//! Where the measured pose of each cycle comes from.
enum class PoseSource {
  Recorded,  //!< the stream's x,y,z (and quaternion): the robot that was recorded
  Command,   //!< the previous cycle's command (an ideal robot; the first row's pose starts it). For a
             //!< stream recorded under another controller, whose poses are not this one's commands.
};

//! The controller's input for row `i` of `stream`: dt from t (the controller's period for the first
//! row), the recorded pose or, with PoseSource::Command after the first row, `previous.pose_command`.
[[nodiscard]] inline Input stream_input(const Controller& controller, const StreamView& stream, std::size_t i,
                                        PoseSource pose_source, const Output& previous) noexcept {
  Input in;
  in.dt = i == 0 ? controller.config().period : stream.t[i] - stream.t[i - 1];
  in.pose_measured.position = Vec3(stream.x[i], stream.y[i], stream.z[i]);
  if (stream.qx.present())
    in.pose_measured.orientation = Quat(stream.qw[i], stream.qx[i], stream.qy[i], stream.qz[i]).normalized();
  if (pose_source == PoseSource::Command && i > 0) in.pose_measured = previous.pose_command;
  in.wrench_sensor.force = Vec3(stream.fx[i], stream.fy[i], stream.fz[i]);
  if (stream.tx.present()) in.wrench_sensor.torque = Vec3(stream.tx[i], stream.ty[i], stream.tz[i]);
  in.sample_age = stream.age.present() ? stream.age[i] : 0.0;
  return in;
}

//! Runs `controller` over every row of `stream`, handing each cycle to `sink(i, output)`. The loop of
//! every replay; allocates nothing itself.
template <class Sink>
ReplaySummary replay_stream(Controller& controller, const StreamView& stream, PoseSource pose_source, Sink&& sink) {
  ReplaySummary summary;
  Output output;
  Mode previous = Mode::Idle;
  for (std::size_t i = 0; i < stream.rows; ++i) {
    const Input in = stream_input(controller, stream, i, pose_source, output);
    const Status s = controller.update(in, output);
    if (s != Status::Ok) ++summary.rows_not_ok;
    if (i > 0 && output.mode != previous) ++summary.mode_switches;
    previous = output.mode;
    summary.mode_changes.observe(output);
    sink(i, static_cast<const Output&>(output));
  }
  summary.rows = stream.rows;
  if (stream.rows > 1) summary.seconds = stream.t[stream.rows - 1] - stream.t[0];
  summary.counters = output.counters;
  return summary;
}

//! Where replay_into() writes each cycle: row-major arrays of `rows` rows, supplied by the caller (the
//! Python binding's numpy arrays). Vectors take 3 values per row, the orientation 4 [x, y, z, w], the
//! posteriors `num_classes` (the model's); enums as their codes.
struct ReplayColumns {
  double* t = nullptr;
  double* position = nullptr;          //!< X_c [m]
  double* orientation = nullptr;       //!< [x, y, z, w]
  double* velocity = nullptr;          //!< [m/s]
  double* angular_velocity = nullptr;  //!< [rad/s]
  double* acceleration = nullptr;      //!< [m/s^2]
  double* force = nullptr;             //!< F_t acted on [N]
  double* force_measured = nullptr;    //!< [N]
  double* x_target = nullptr;          //!< [m]
  double* force_norm = nullptr;
  double* angle = nullptr;
  double* distance = nullptr;
  double* posteriors = nullptr;
  std::size_t num_classes = 0;
  double* belief = nullptr;            //!< of each candidate, `num_candidates` per row
  std::size_t num_candidates = 0;      //!< the controller's (a replay does not change them)
  double* guidance = nullptr;
  double* tracking_error = nullptr;    //!< [m]
  double* release_elapsed = nullptr;   //!< [s]
  double* desired_velocity = nullptr;  //!< X_d' [m/s]
  double* damping = nullptr;           //!< D of Eq. 6 [N s/m]
  double* mass = nullptr;              //!< M of Eq. 6 [kg]
  double* tank_level = nullptr;        //!< [J]
  double* port_energy = nullptr;       //!< [J]
  std::uint8_t* status = nullptr;
  std::uint8_t* mode = nullptr;
  std::uint8_t* behaviour = nullptr;
  std::uint8_t* latch = nullptr;
  std::int32_t* selected_target = nullptr;
  std::int32_t* reached_target = nullptr;
  std::int32_t* features_target = nullptr;
  bool* saturated = nullptr;
  bool* tank_depleted = nullptr;
};

//! Arrays of its own for replay_into(), for callers that have none (the benchmarks, the tests): one block
//! per element type for `rows` rows, laid out as ReplayColumns. `touch`: written once now (a buffer reused
//! from replay to replay); otherwise fresh from the allocator, as numpy's arrays are, so the kernel maps
//! and zeroes its pages during the first replay. Movable; the columns keep pointing into its blocks.
struct ReplayBuffers {
  ReplayBuffers(std::size_t rows, std::size_t num_classes, std::size_t num_candidates, bool touch = true);

  std::unique_ptr<double[]> doubles;
  std::unique_ptr<std::uint8_t[]> codes;
  std::unique_ptr<std::int32_t[]> indices;
  std::unique_ptr<bool[]> flags;
  ReplayColumns columns;
};

//! Runs `controller` over `stream` writing every cycle's output into `out` (every pointer set, each
//! array holding stream.rows rows). Allocates nothing.
ReplaySummary replay_into(Controller& controller, const StreamView& stream, PoseSource pose_source,
                          const ReplayColumns& out);

//! Runs `controller` over `stream` writing the per-step table to `out`.
ReplaySummary replay(Controller& controller, const CsvTable& stream, std::ostream& out,
                     PoseSource pose_source = PoseSource::Recorded);

}  // namespace sharc::io
