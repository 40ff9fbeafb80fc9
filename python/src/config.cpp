// sharc.Config: the core's configuration (ControllerConfig). Read through the YAML reader the CLI uses
// (a dict becomes a YAML document first), written from the parameter tables, so every parameter is
// covered and every error is the CLI's.
#include "bindings.hpp"
#include "config.hpp"

#include <sstream>

namespace sharc::python {

namespace {

// Python value of each parameter type (some types only other layers' tables have).
py::object value(double v) { return py::float_(v); }
py::object value(int v) { return py::int_(v); }
[[maybe_unused]] py::object value(unsigned v) { return py::int_(v); }
[[maybe_unused]] py::object value(std::size_t v) { return py::int_(v); }
py::object value(bool v) { return py::bool_(v); }
[[maybe_unused]] py::object value(const std::string& v) { return py::str(v); }
py::object value(const Vec3& v) { return py::list(py::make_tuple(v.x(), v.y(), v.z())); }
py::object value(const Quat& q) { return py::list(py::make_tuple(q.x(), q.y(), q.z(), q.w())); }
py::object value(const AxisFlags& f) { return py::list(py::make_tuple(f[0], f[1], f[2])); }
py::object value(const Points& points) {
  py::list l;
  for (const Vec3& p : points) l.append(value(p));
  return l;
}
py::object value(const BehaviourMap& map) {
  py::dict d;
  for (const auto& [name, behaviour] : map) d[py::str(name)] = py::str(std::string(to_string(behaviour)));
  return d;
}
py::object value(PredictionRule r) { return py::str(std::string(to_string(r))); }
py::object value(AdmittanceLaw law) { return py::str(std::string(to_string(law))); }
py::object value(TargetSource source) { return py::str(std::string(to_string(source))); }
py::object value(const LearnedPlaces& places) {
  py::list l;
  for (const LearnedPlace& p : places) {
    py::dict d;
    d["position"] = value(p.position);
    d["visits"] = py::int_(p.visits);
    d["idle"] = py::float_(p.idle);
    l.append(d);
  }
  return l;
}

// The tables as nested dicts.
struct DictWriter {
  py::dict& out;
  template <class T>
  void operator()(const ParameterInfo& p, const T& v) const {
    out[py::str(std::string(p.name))] = value(v);
  }
  template <class Sub>
  void section(const SectionInfo& s, const Sub& sub) const {
    py::dict nested;
    DictWriter w{nested};
    Sub::visit_parameters(sub, w);
    if constexpr (HasSections<Sub>) Sub::visit_sections(sub, w);
    out[py::str(std::string(s.name))] = nested;
  }
};

// One row per parameter: key, type, default (the value in `config`), unit, bounds, description.
struct TableWriter {
  py::list& out;
  std::string prefix;
  template <class T>
  void operator()(const ParameterInfo& p, const T& v) const {
    py::dict row;
    row["key"] = prefix + std::string(p.name);
    row["type"] = std::string(io::type_name(v));
    row["value"] = value(v);
    row["unit"] = std::string(p.unit);
    const bool numeric = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;
    const bool vector = std::is_same_v<T, Vec3> || std::is_same_v<T, Points>;
    row["bounds"] = (numeric || vector) ? py::object(py::str(p.bounds.requirement())) : py::object(py::none());
    row["description"] = std::string(p.description);
    out.append(row);
  }
  template <class Sub>
  void section(const SectionInfo& s, const Sub& sub) const {
    TableWriter w{out, prefix + std::string(s.name) + "."};
    Sub::visit_parameters(sub, w);
    if constexpr (HasSections<Sub>) Sub::visit_sections(sub, w);
  }
};

}  // namespace

py::dict PyConfig::to_dict() const {
  py::dict d;
  DictWriter w{d};
  ControllerConfig::visit_parameters(config, w);
  ControllerConfig::visit_sections(config, w);
  return d;
}

std::string PyConfig::to_yaml(bool comments) const {
  std::ostringstream out;
  io::dump_yaml(out, config, comments);
  return out.str();
}

PyConfig PyConfig::from(const py::handle& obj) {
  if (py::isinstance<PyConfig>(obj)) return obj.cast<PyConfig>();
  std::string source;
  const io::ConfigDocument doc = config_document(obj, &source);
  return PyConfig{io::controller_config(doc), source};
}

void bind_config(py::module_& m) {
  py::class_<PyConfig>(m, "Config", R"doc(
The controller's configuration: the sections period, wrench, admittance, motion, intention, targets,
shared and safety of the YAML document (config/default.yaml, docs/PARAMETERS.md).

Config() holds the defaults. Config.load(path), Config.from_dict(d) and Config.from_yaml(text) read a
document through the same reader as `sharc --config`: an omitted key keeps its default, an unknown key,
a wrong type or an invalid value raises sharc.ConfigError naming the field. Sections of other layers
(operator, case_study, ros) are accepted and ignored here (sharc.sim.case_study reads them).
)doc")
      .def(py::init<>(), "The defaults (those of config/default.yaml).")
      .def_static(
          "load", [](const py::handle& path) { return PyConfig::from(py::str(to_path(path, "path").string())); },
          py::arg("path"), "Reads a YAML configuration file. Raises sharc.ConfigError (with file, line, column).")
      .def_static(
          "from_dict",
          [](const py::dict& d) { return PyConfig::from(d); }, py::arg("d"),
          "A configuration from a nested dict shaped like the YAML document ({'safety': {'force_limit': 100.0}}).\n"
          "Omitted keys keep their defaults. Raises sharc.ConfigError naming the field, with the CLI's message.")
      .def_static(
          "from_yaml",
          [](const std::string& text, const std::string& name) {
            return PyConfig{io::controller_config(io::parse_yaml(text, name)), name};
          },
          py::arg("text"), py::arg("name") = "<yaml>", "A configuration from YAML text (`name` appears in errors).")
      .def("to_dict", &PyConfig::to_dict,
           "Every parameter, as a nested dict in document order (vectors as lists, quaternions [x, y, z, w]).\n"
           "Config.from_dict(c.to_dict()) == c.")
      .def("to_yaml", &PyConfig::to_yaml, py::arg("comments") = true,
           "The configuration as YAML (what `sharc config` writes), with each parameter's description and unit.")
      .def_static(
          "parameters",
          []() {
            const ControllerConfig defaults;
            py::list rows;
            TableWriter w{rows, ""};
            ControllerConfig::visit_parameters(defaults, w);
            ControllerConfig::visit_sections(defaults, w);
            return rows;
          },
          "Every parameter: dicts with key ('safety.force_limit'), type, value (the default), unit, bounds and "
          "description, as in docs/PARAMETERS.md.")
      .def_readonly("source", &PyConfig::source, "Where it came from: a path, '<dict>', '<yaml>' or '' (defaults).")
      .def("__eq__", [](const PyConfig& a, const PyConfig& b) { return a.to_dict().equal(b.to_dict()); })
      .def("__eq__", [](const PyConfig&, const py::object&) { return false; })  // anything else: not equal
      .def("__repr__", [](const PyConfig& c) {
        return "sharc.Config(" + (c.source.empty() ? std::string("defaults") : "'" + c.source + "'") + ")";
      });
}

}  // namespace sharc::python
