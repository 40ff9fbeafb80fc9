#pragma once
//! Labelled intention datasets: one row per classified control cycle, the classifier's three features
//! (Sec. 4) and the class the operator was acting out.
//!   force_norm,angle,distance,label[,user][,t]
//! force_norm [N] and distance [m] are >= 0, angle [rad] is in [0, pi]; `user` is a non-negative integer
//! id, `t` [s] the time of the sample within that user's session. Rows are time series: keep file order.

#include "sharc/features.hpp"

#include <Eigen/Core>

#include <array>

#include <cstddef>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace sharc::learn {

//! Class names sharc knows, in the canonical order (the paper's Table 1, then the lab recordings'
//! extra class). A dataset's classes are listed in this order; unknown names follow in order of
//! first appearance.
[[nodiscard]] const std::vector<std::string>& known_labels();

struct Dataset {
  std::string file;
  Eigen::MatrixXd x;                     //!< n x 3: force_norm [N], angle [rad], distance [m]
  std::vector<int> y;                    //!< class index into class_names, per row
  std::vector<std::string> class_names;
  std::vector<int> user;                 //!< user id per row; empty when the file has no user column
  std::vector<double> t;                 //!< time per row [s]; empty when the file has no t column
  std::vector<long> line;                //!< 1-based source line per row (for messages)
  //! n x 9 (kMotionColumns: the operator force [N], the velocity the controller commanded when it
  //! classified the row [m/s], the path's direction start -> goal, base frame), what the rich inputs
  //! read; empty when the file does not carry them.
  Eigen::MatrixXd motion;

  [[nodiscard]] std::size_t size() const noexcept { return y.size(); }
  [[nodiscard]] bool has_motion() const noexcept { return motion.rows() > 0; }
  [[nodiscard]] bool has_user() const noexcept { return !user.empty(); }
  [[nodiscard]] bool has_time() const noexcept { return !t.empty(); }
  //! Number of rows per class.
  [[nodiscard]] std::vector<std::size_t> class_counts() const;
};

//! Reads and validates a dataset: a CSV file as above, or a recording's directory (io/recording.hpp),
//! of which it takes the completed steps' rows in order, with their t and label, leaving out the
//! zero-force rows of every class but accompany. Every problem is an io::InputError at file:line:column. With
//! `classes` given (a model's class names), labels must be among them and index into that list;
//! otherwise the class list is taken from the data (see known_labels()).
[[nodiscard]] Dataset read_dataset(const std::filesystem::path& path,
                                   const std::vector<std::string>* classes = nullptr);
[[nodiscard]] Dataset parse_dataset(const std::string& text, const std::string& name,
                                    const std::vector<std::string>* classes = nullptr);

//! A dataset from arrays (the Python binding): `x` n x 3 (force_norm, angle, distance), a label per row,
//! optional `user` ids and times `t` (empty: none). The rows pass the checks read_dataset() makes, with
//! its messages; each problem is std::invalid_argument "row i: ...". `classes` as for read_dataset().
[[nodiscard]] Dataset make_dataset(const Eigen::MatrixXd& x, const std::vector<std::string>& labels,
                                   const std::vector<double>& user = {}, const std::vector<double>& t = {},
                                   const std::vector<std::string>* classes = nullptr);

//! The class list read_dataset() makes of these labels: the known_labels() present, in that order, then
//! the others in order of first appearance. std::invalid_argument beyond kMaxClasses classes.
[[nodiscard]] std::vector<std::string> class_names_of(const std::vector<std::string>& labels);

//! The rows of several datasets one after the other (each keeps its own blocks). The class list is
//! the union, ordered as read_dataset() orders it.
[[nodiscard]] Dataset concatenate(const std::vector<Dataset>& parts);

//! Rows `rows` of `data` (in that order), same class list.
[[nodiscard]] Dataset subset(const Dataset& data, const std::vector<std::size_t>& rows);

//! The optional columns of Dataset::motion, in its column order. A file has all of them or none.
inline constexpr std::array<const char*, 9> kMotionColumns{
    "force_base_x",  "force_base_y",  "force_base_z",  "velocity_command_x", "velocity_command_y",
    "velocity_command_z", "path_direction_x", "path_direction_y", "path_direction_z"};

//! The header the generator writes; with `motion`, the kMotionColumns follow.
[[nodiscard]] std::string dataset_header(bool motion = false);
inline constexpr const char* kDatasetHeader = "force_norm,angle,distance,label,user,t";
//! One row in that layout; `t` [s].
void write_dataset_row(std::ostream& out, const Features& f, const std::string& label, int user, double t);
//! One row with the motion columns: force_base [N], velocity_command [m/s], path_direction.
void write_dataset_row(std::ostream& out, const Features& f, const std::string& label, int user, double t,
                       const Vec3& force_base, const Vec3& velocity_command, const Vec3& path_direction);

//! FNV-1a 64-bit hash of a file's bytes as 16 hex digits (provenance of a model's training data); of a
//! recording's directory: its completed files in name order, each name and then its bytes.
[[nodiscard]] std::string file_fingerprint(const std::filesystem::path& path);

}  // namespace sharc::learn
