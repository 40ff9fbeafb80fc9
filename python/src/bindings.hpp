#pragma once
//! What the parts of the sharc Python module share: array conversion with checks that name the argument,
//! the Python enums and exceptions, YAML and JSON to and from Python objects, the data directory.

#include "io/config_yaml.hpp"
#include "sharc/controller.hpp"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <string>

namespace sharc::python {

namespace py = pybind11;

//! A float64 array of any strides (forcecast: integers, float32 and lists are converted).
using Array = py::array_t<double, py::array::forcecast>;

//! `obj` as a 2-D array of `cols` columns (a 1-D array of `cols` values is one row when `allow_row`).
//! ValueError "what: expected an array of shape (n, 3), got (5, 2)"; TypeError when not numeric.
[[nodiscard]] Array matrix(const py::handle& obj, const std::string& what, py::ssize_t cols, bool allow_row = false);
//! `obj` as a 1-D array (of `size` values, when size >= 0).
[[nodiscard]] Array vector(const py::handle& obj, const std::string& what, py::ssize_t size = -1);
//! ValueError "what[17, 1] is nan" at the first non-finite value.
void require_finite(const Array& a, const std::string& what);
//! Three finite numbers.
[[nodiscard]] Vec3 vec3(const py::handle& obj, const std::string& what);
//! A unit quaternion [x, y, z, w] (normalised; its norm must be within 1e-3 of 1, as in a stream).
[[nodiscard]] Quat quaternion(const py::handle& obj, const std::string& what);

[[nodiscard]] py::array_t<double> to_numpy(const Vec3& v);
[[nodiscard]] py::array_t<double> to_numpy(const Quat& q);  //!< [x, y, z, w]

//! The enum.IntEnum classes of the module (Status, Mode, Behaviour, Latch), made at import.
void make_enums(py::module_& m);
[[nodiscard]] py::object to_python(Status s);
[[nodiscard]] py::object to_python(Mode m);
[[nodiscard]] py::object to_python(Behaviour b);
[[nodiscard]] py::object to_python(Latch l);

//! sharc.InputError (a ValueError) and sharc.ConfigError (an InputError naming the field), and the
//! translation of io::InputError and ConfigError into them.
void make_exceptions(py::module_& m);

//! A Python object (dict, list, number, bool, string, None, numpy array) as a YAML node, to be read by
//! the same readers as a YAML file. `path` names it in TypeErrors.
[[nodiscard]] YAML::Node to_yaml(const py::handle& obj, const std::string& path);
//! A configuration document from a path (str or os.PathLike), a dict, or None (the bundled
//! config/default.yaml). `source` receives what to call it in summaries (the path, or "<dict>").
[[nodiscard]] io::ConfigDocument config_document(const py::handle& obj, std::string* source = nullptr);

[[nodiscard]] py::object to_python(const nlohmann::json& j);

//! Where the bundled config/, models/ and data/ are: $SHARC_DATA_DIR, else the source tree.
[[nodiscard]] std::filesystem::path data_dir();
//! A str or os.PathLike as a path (TypeError otherwise).
[[nodiscard]] std::filesystem::path to_path(const py::handle& obj, const std::string& what);

//! Throws ValueError with `message`.
[[noreturn]] void value_error(const std::string& message);

//! The module's parts.
void bind_config(py::module_& m);
void bind_model(py::module_& m);
void bind_controller(py::module_& m);
void bind_learn(py::module_& m);
void bind_sim(py::module_& m);

}  // namespace sharc::python
