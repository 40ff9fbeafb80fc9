// sharc.sim: the paper's case study (Sec. 7) as `sharc case-study` runs it, returning summary.json.
#include "bindings.hpp"
#include "config.hpp"
#include "model.hpp"

#include "io/error.hpp"
#include "io/model_json.hpp"
#include "sim/case_study.hpp"
#include "sim/case_study_operator.hpp"
#include "sim/case_study_setup.hpp"

namespace sharc::python {

namespace {

// An integer keyword, with its name in the error (pybind11's own cast error names nothing).
template <class T>
T integer_arg(const py::object& value, const char* name) {
  try {
    if (py::isinstance<py::bool_>(value) || !py::isinstance<py::int_>(value)) throw py::cast_error();
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + ": expected an integer in range, got " + std::string(py::repr(value)));
  }
}

// The document `config` with the keywords as case_study keys, as case_study() reads it.
io::ConfigDocument keyword_document(const py::object& config, const py::kwargs& options, std::string* source) {
  io::ConfigDocument doc;
  if (py::isinstance<PyConfig>(config)) {
    const PyConfig& c = config.cast<const PyConfig&>();
    if (source) *source = c.source.empty() ? "<Config>" : c.source;
    doc = io::parse_yaml(c.to_yaml(false), "");  // the core's sections; the case study's from the keywords
  } else {
    doc = config_document(config, source);
  }
  for (const auto& [key, value] : options) {
    const std::string k = key.cast<std::string>();
    doc.root["case_study"][k] = to_yaml(value, "case_study." + k);
  }
  return doc;
}

py::object case_study(const py::object& config, const py::object& model, const py::object& users,
                      const py::object& trials, const py::object& seed, const py::object& first_user,
                      const std::string& plant, bool faults,
                      const py::object& modes, const std::string& prediction, const std::string& tank, int threads,
                      const py::object& out,
                      const py::kwargs& options) {
  std::string config_source;
  // Keywords beyond the named ones are keys of the case_study section (goal_tolerance=0.03; the fault
  // rates, case_study.faults, come with the config, since `faults` is the switch), read, checked and
  // reported like the document's own.
  const io::ConfigDocument doc = keyword_document(config, options, &config_source);
  std::string model_source;
  std::optional<MlpModel> m;
  if (py::isinstance<py::str>(model) && model.cast<std::string>() == "default") {
    const auto path = data_dir() / "models/default.json";
    model_source = path.string();
    m = io::load_model(path).model;
  } else {
    m = optional_model(model, &model_source);
  }
  sim::CaseStudyOverrides o;
  if (!users.is_none()) o.users = integer_arg<int>(users, "users");
  if (!trials.is_none()) o.trials = integer_arg<int>(trials, "trials");
  if (!seed.is_none()) o.seed = integer_arg<unsigned>(seed, "seed");
  if (!first_user.is_none()) {
    o.first_user = integer_arg<int>(first_user, "first_user");
    if (*o.first_user < 0) value_error("first_user: must be >= 0, got " + std::to_string(*o.first_user));
  }
  o.faults = faults;
  o.plant = plant;
  if (!modes.is_none()) {
    if (py::isinstance<py::str>(modes)) throw py::type_error("modes: expected a list of mode names, got a string");
    o.modes = modes.cast<std::vector<std::string>>();
  }
  o.prediction = prediction;
  o.tank = tank;
  o.threads = threads;
  sim::CaseStudyRun cs;
  try {
    cs = sim::case_study_run(doc, std::move(m), o);
  } catch (const io::InputError& e) {
    // A value the keywords gave has no place in the file: the error is the keyword's, not the file's.
    if (e.line() == 0 && !e.field().empty() && !options.empty()) throw io::InputError("", 0, 0, e.message(), e.field());
    throw;
  } catch (const std::invalid_argument& e) {
    if (dynamic_cast<const ConfigError*>(&e)) throw;
    value_error(e.what());
  }
  if (!out.is_none()) {
    cs.out_dir = to_path(out, "out");
    std::filesystem::create_directories(cs.out_dir);
  }
  nlohmann::json summary;
  {
    py::gil_scoped_release release;
    summary = sim::summary_json(sim::run_case_study(cs));
  }
  summary["config"] = sim::case_study_options(cs, config_source, model_source, plant);
  return to_python(summary);
}

// Reads the whole document as case_study() would (controller, case_study and operator sections) and runs
// nothing: a study checks every configuration before it starts any.
void check_config(const py::object& config) {
  const io::ConfigDocument doc = keyword_document(config, py::kwargs(), nullptr);
  try {
    (void)sim::case_study_run(doc, std::nullopt, sim::CaseStudyOverrides{});
  } catch (const std::invalid_argument& e) {
    if (dynamic_cast<const ConfigError*>(&e)) throw;
    value_error(e.what());
  }
}

py::list modes() {
  py::list l;
  for (const sim::CaseStudyMode& m : sim::case_study_modes()) {
    py::dict d;
    d["name"] = m.name;
    d["shared"] = m.shared;
    d["description"] = m.description;
    l.append(d);
  }
  return l;
}

}  // namespace

void bind_sim(py::module_& m) {
  m.doc() = "Simulation: the paper's case study (sharc case-study).";
  m.def("case_study", &case_study, py::arg("config") = py::none(), py::arg("model") = "default", py::kw_only(),
        py::arg("users") = py::none(), py::arg("trials") = py::none(), py::arg("seed") = py::none(),
        py::arg("first_user") = py::none(), py::arg("plant") = "mujoco", py::arg("faults") = false, py::arg("modes") = py::none(),
        py::arg("prediction") = "", py::arg("tank") = "", py::arg("threads") = 0, py::arg("out") = py::none(),
        R"doc(The paper's pick-and-place case study (Sec. 7), shared vs passive, on held-out simulated users, as
`sharc case-study` runs it (src/sim/case_study.hpp). Returns the summary.json object as a dict: one
entry per mode (shared and passive by default) with force_mean, force_max, fatigue_*, path_length,
completion_time, tasks_completed, ..., the statistics across modes, and config (what ran).

config: a path, a dict (a whole document: its case_study and operator sections apply too), a sharc.Config
(the core's sections) or None (config/default.yaml). model: a sharc.Model, a path, 'default'
(models/default.json) or None (no intention estimation). first_user: the index of the first user (users
first_user .. first_user + users - 1, each with the seed and operator it has in any run, so a population
run in blocks gives the same users). users, trials, seed, faults, modes (a list:
passive, variable_duchaine, variable_lecours, shared, shared_paper, shared_belief), prediction ('paper',
'belief', 'both'; '' for targets.prediction), tank ('on', 'off'; '' for tank.enabled) and threads (0: one per core; the results do not depend on it) as the CLI's options;
plant: 'mujoco' (the simulated iiwa) or 'ideal'. Any other keyword is a key of the case_study section
(goal_tolerance=0.03, dwell_time=0.5, ...). out: a directory for the per-step logs. The GIL is released
while it runs; deterministic for a given configuration.)doc");
  m.def("check_config", &check_config, py::arg("config"),
        "Reads `config` (a path, a dict or a sharc.Config) as case_study() would, its controller, case_study and "
        "operator sections, and runs nothing. Raises sharc.ConfigError (or InputError) naming the field.");
  m.def(
      "population_id",
      [](int user) {
        if (user < 0) value_error("user: must be >= 0, got " + std::to_string(user));
        return sim::case_study_population_id(user);
      },
      py::arg("user"),
      "The population id (the operator section's draw) of case-study user `user`: each population of simulated "
      "users has its own range (src/sim/case_study_operator.hpp).");
  m.def("modes", &modes,
        "The strategies case_study() runs: dicts with name, shared (H-L control on: the modes that read the "
        "shared controller's sections) and description.");
}

}  // namespace sharc::python
