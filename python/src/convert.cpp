#include "bindings.hpp"

#include "io/error.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <system_error>

namespace sharc::python {

void value_error(const std::string& message) { throw py::value_error(message); }

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

Array as_array(const py::handle& obj, const std::string& what) {
  if (obj.is_none()) throw py::type_error(what + ": expected an array of numbers, got None");
  Array a = Array::ensure(obj);
  if (!a) throw py::type_error(what + ": expected an array of numbers, got " + std::string(py::str(py::type::of(obj).attr("__name__"))));
  return a;
}

std::string number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

}  // namespace

Array matrix(const py::handle& obj, const std::string& what, py::ssize_t cols, bool allow_row) {
  Array a = as_array(obj, what);
  if (allow_row && a.ndim() == 1 && a.shape(0) == cols) return a.reshape({py::ssize_t{1}, cols});
  if (a.ndim() != 2 || a.shape(1) != cols)
    value_error(what + ": expected an array of shape (n, " + std::to_string(cols) + "), got " + shape_text(a));
  return a;
}

Array vector(const py::handle& obj, const std::string& what, py::ssize_t size) {
  Array a = as_array(obj, what);
  if (a.ndim() != 1 || (size >= 0 && a.shape(0) != size))
    value_error(what + ": expected an array of shape (" + (size >= 0 ? std::to_string(size) : std::string("n")) +
                ",), got " + shape_text(a));
  return a;
}

void require_finite(const Array& a, const std::string& what) {
  if (a.ndim() == 1) {
    const auto v = a.unchecked<1>();
    for (py::ssize_t i = 0; i < v.shape(0); ++i)
      if (!std::isfinite(v(i))) value_error(what + "[" + std::to_string(i) + "] is " + number(v(i)));
  } else if (a.ndim() == 2) {
    const auto v = a.unchecked<2>();
    for (py::ssize_t i = 0; i < v.shape(0); ++i)
      for (py::ssize_t j = 0; j < v.shape(1); ++j)
        if (!std::isfinite(v(i, j)))
          value_error(what + "[" + std::to_string(i) + ", " + std::to_string(j) + "] is " + number(v(i, j)));
  }
}

Vec3 vec3(const py::handle& obj, const std::string& what) {
  const Array a = vector(obj, what, 3);
  require_finite(a, what);
  const auto v = a.unchecked<1>();
  return Vec3(v(0), v(1), v(2));
}

Quat quaternion(const py::handle& obj, const std::string& what) {
  const Array a = vector(obj, what, 4);
  require_finite(a, what);
  const auto v = a.unchecked<1>();
  const Quat q(v(3), v(0), v(1), v(2));
  if (std::abs(q.norm() - 1.0) > 1e-3)
    value_error(what + ": quaternion [x, y, z, w] has norm " + number(q.norm()) + ", expected 1");
  return q.normalized();
}

py::array_t<double> to_numpy(const Vec3& v) {
  py::array_t<double> a(3);
  auto m = a.mutable_unchecked<1>();
  for (int i = 0; i < 3; ++i) m(i) = v[i];
  return a;
}

py::array_t<double> to_numpy(const Quat& q) {
  py::array_t<double> a(4);
  auto m = a.mutable_unchecked<1>();
  m(0) = q.x();
  m(1) = q.y();
  m(2) = q.z();
  m(3) = q.w();
  return a;
}

// ---- enums -----------------------------------------------------------------------------------------

namespace {
// Made once at import and kept for the life of the interpreter (module objects are never unloaded).
py::object* g_status = nullptr;
py::object* g_mode = nullptr;
py::object* g_behaviour = nullptr;
py::object* g_latch = nullptr;

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

template <class E>
py::object make_enum(py::module_& m, const char* name, std::initializer_list<E> values, const char* doc) {
  py::list members;
  for (E e : values) members.append(py::make_tuple(upper(to_string(e)), static_cast<int>(e)));
  py::object cls = py::module_::import("enum").attr("IntEnum")(name, members, py::arg("module") = "sharc");
  cls.attr("__doc__") = doc;
  m.attr(name) = cls;
  return cls;
}
}  // namespace

void make_enums(py::module_& m) {
  g_status = new py::object(make_enum<Status>(
      m, "Status",
      {Status::Ok, Status::Taring, Status::AwaitingRelease, Status::InvalidInput, Status::StaleSensor,
       Status::ProtectiveStop, Status::NonFiniteRecovered, Status::TrackingError},
      "Result of one control cycle (sharc/status.hpp). Anything but OK means the controller is holding "
      "(decelerating to rest, operator force ignored) or refusing to start. name.lower() is the text of "
      "`sharc replay`'s status column."));
  g_mode = new py::object(make_enum<Mode>(m, "Mode", {Mode::Idle, Mode::Active, Mode::Guiding, Mode::Passive, Mode::Hold},
                                          "Operating mode of the shared controller (Algorithm 1 and the states around it)."));
  g_behaviour = new py::object(make_enum<Behaviour>(
      m, "Behaviour",
      {Behaviour::None, Behaviour::Accompany, Behaviour::Opposite, Behaviour::Coinciding, Behaviour::CoincidingDeviation},
      "The controller's interpretation of the operator (the paper's Table 1); NONE: nothing classified."));
  g_latch = new py::object(make_enum<Latch>(
      m, "Latch",
      {Latch::None, Latch::AwaitingRelease, Latch::StaleSensor, Latch::ProtectiveStop, Latch::TrackingError},
      "The latched part of a hold: what must happen before it ends (the operator lets go)."));
}

py::object to_python(Status s) { return (*g_status)(static_cast<int>(s)); }
py::object to_python(Mode v) { return (*g_mode)(static_cast<int>(v)); }
py::object to_python(Behaviour b) { return (*g_behaviour)(static_cast<int>(b)); }
py::object to_python(Latch l) { return (*g_latch)(static_cast<int>(l)); }

// ---- exceptions ------------------------------------------------------------------------------------

namespace {
PyObject* g_input_error = nullptr;
PyObject* g_config_error = nullptr;

void set_error(PyObject* type, const std::string& text, const std::string& message, const std::string& field,
                        const std::string& file, long line, long column) {
  py::object exc = py::reinterpret_borrow<py::object>(type)(text);
  exc.attr("message") = message;
  exc.attr("field") = field.empty() ? py::object(py::none()) : py::object(py::str(field));
  exc.attr("file") = file.empty() ? py::object(py::none()) : py::object(py::str(file));
  exc.attr("line") = line > 0 ? py::object(py::int_(line)) : py::object(py::none());
  exc.attr("column") = column > 0 ? py::object(py::int_(column)) : py::object(py::none());
  PyErr_SetObject(type, exc.ptr());
}
}  // namespace

void make_exceptions(py::module_& m) {
  g_input_error = PyErr_NewExceptionWithDoc(
      "sharc.InputError",
      "A problem in an input: a file, an array, a document. str() is what `sharc` prints after 'sharc: error: ' "
      "(file:line:column: message for a file). Attributes: message (without the location), file, line, column "
      "(None when unknown), field (the configuration value at fault, or None).",
      PyExc_ValueError, nullptr);
  g_config_error = PyErr_NewExceptionWithDoc(
      "sharc.ConfigError",
      "A configuration or model value is invalid. field names it as a dotted path ('admittance.mass[1]'); "
      "message is the core's 'field: what', the text `sharc` prints for it; file, line and column locate it "
      "in a YAML file (None for a dict).",
      g_input_error, nullptr);
  m.attr("InputError") = py::reinterpret_borrow<py::object>(g_input_error);
  m.attr("ConfigError") = py::reinterpret_borrow<py::object>(g_config_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::InputError& e) {
      // A document made from a dict has no file: its errors are the message alone.
      const std::string text = e.file().empty() ? e.message() : std::string(e.what());
      set_error(e.field().empty() ? g_input_error : g_config_error, text, e.message(), e.field(), e.file(), e.line(),
            e.column());
    } catch (const ConfigError& e) {
      set_error(g_config_error, e.what(), e.what(), e.field(), "", 0, 0);
    }
  });
}

// ---- YAML and JSON ----------------------------------------------------------------------------------

namespace {

// A configuration is a few levels deep; a dict or list that contains itself would recurse until the C++
// stack overflows (Python raises RecursionError for the same), so the depth is bounded.
constexpr int kMaxConfigDepth = 32;

YAML::Node to_yaml_at(const py::handle& obj, const std::string& path, int depth) {
  const std::string where = path.empty() ? std::string("the configuration") : path;
  if (depth > kMaxConfigDepth)
    value_error(where + ": nested more than " + std::to_string(kMaxConfigDepth) +
                " levels deep (a dict or list that contains itself?)");
  if (obj.is_none()) return YAML::Node(YAML::NodeType::Null);
  // numpy scalars (np.float64(0.5), np.bool_(True)) as the Python values they hold.
  if (py::hasattr(obj, "dtype") && py::hasattr(obj, "item") && !py::isinstance<py::array>(obj))
    return to_yaml_at(obj.attr("item")(), path, depth);
  if (py::isinstance<py::bool_>(obj)) return YAML::Node(std::string(obj.cast<bool>() ? "true" : "false"));
  if (py::isinstance<py::int_>(obj)) return YAML::Node(std::string(py::str(obj)));
  if (py::isinstance<py::float_>(obj)) {
    const double x = obj.cast<double>();
    // YAML's names for the non-finite values, so the reader's "must be finite" names the key.
    if (std::isnan(x)) return YAML::Node(std::string(".nan"));
    if (std::isinf(x)) return YAML::Node(std::string(x > 0 ? ".inf" : "-.inf"));
    return YAML::Node(number(x));
  }
  if (py::isinstance<py::str>(obj)) return YAML::Node(obj.cast<std::string>());
  if (py::isinstance<py::dict>(obj)) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [key, value] : obj.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key))
        throw py::type_error(where + ": keys must be strings, got " + std::string(py::repr(key)));
      const std::string k = key.cast<std::string>();
      map[k] = to_yaml_at(value, path.empty() ? k : path + "." + k, depth + 1);
    }
    return map;
  }
  if (py::isinstance<py::array>(obj)) return to_yaml_at(obj.attr("tolist")(), path, depth);
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    YAML::Node seq(YAML::NodeType::Sequence);
    std::size_t i = 0;
    for (const auto& item : obj) seq.push_back(to_yaml_at(item, where + "[" + std::to_string(i++) + "]", depth + 1));
    return seq;
  }
  throw py::type_error(where + ": a " + std::string(py::str(py::type::of(obj).attr("__name__"))) +
                       " is not a configuration value (numbers, bools, strings, lists and dicts are)");
}

}  // namespace

YAML::Node to_yaml(const py::handle& obj, const std::string& path) { return to_yaml_at(obj, path, 0); }

std::filesystem::path to_path(const py::handle& obj, const std::string& what) {
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::hasattr(obj, "__fspath__")) return obj.attr("__fspath__")().cast<std::string>();
  throw py::type_error(what + ": expected a path (str or os.PathLike), got " +
                       std::string(py::str(py::type::of(obj).attr("__name__"))));
}

io::ConfigDocument config_document(const py::handle& obj, std::string* source) {
  if (obj.is_none()) {
    const auto path = data_dir() / "config/default.yaml";
    if (source) *source = path.string();
    return io::load_yaml(path);
  }
  if (py::isinstance<py::dict>(obj)) {
    if (source) *source = "<dict>";
    io::ConfigDocument doc{"", to_yaml(obj, "")};
    if (doc.root.IsNull()) doc.root = YAML::Node(YAML::NodeType::Map);
    return doc;
  }
  const auto path = to_path(obj, "config");
  if (source) *source = path.string();
  return io::load_yaml(path);
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    default: return py::none();
  }
}

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("SHARC_DATA_DIR")) return env;
  return SHARC_SOURCE_DIR;
}

}  // namespace sharc::python
