// sharc.learn: train and evaluate the intention classifier on arrays, generate a simulated dataset.
// The same functions as `sharc train`, `sharc evaluate` and `sharc generate`.
#include "bindings.hpp"
#include "config.hpp"
#include "model.hpp"

#include "learn/dataset.hpp"
#include "learn/metrics.hpp"
#include "learn/provenance.hpp"
#include "learn/stream.hpp"
#include "learn/trainer.hpp"
#include "sim/dataset.hpp"
#include "sim/population_config.hpp"

#include <cmath>

namespace sharc::python {

namespace {

// Labels by name: strings as they are, integers as indices into `class_names`.
std::vector<std::string> label_names(const py::handle& y, const std::vector<std::string>* class_names) {
  std::vector<std::string> labels;
  if (py::isinstance<py::str>(y)) throw py::type_error("y: expected one label per row, got a string");
  std::size_t i = 0;
  for (const auto& item : py::iter(y)) {
    if (py::isinstance<py::str>(item)) {
      labels.push_back(item.cast<std::string>());
    } else if (py::isinstance<py::bytes>(item)) {
      labels.push_back(item.cast<std::string>());
    } else {
      PyObject* index = PyNumber_Index(item.ptr());
      if (!index) {
        PyErr_Clear();
        throw py::type_error("y[" + std::to_string(i) + "]: expected a class name or an integer class index, got " +
                             std::string(py::repr(item)));
      }
      long k = PyLong_AsLong(index);
      Py_DECREF(index);
      if (k == -1 && PyErr_Occurred()) {  // beyond a C long: out of range like any other bad index
        PyErr_Clear();
        k = -1;
      }
      if (!class_names)
        value_error("y: integer labels index class_names: give class_names=[...] (or the labels by name)");
      if (k < 0 || static_cast<std::size_t>(k) >= class_names->size())
        value_error("y[" + std::to_string(i) + "]: class index " + std::to_string(k) + " is not in [0, " +
                    std::to_string(class_names->size()) + ")");
      labels.push_back((*class_names)[static_cast<std::size_t>(k)]);
    }
    ++i;
  }
  return labels;
}

std::vector<double> optional_column(const py::handle& obj, const char* what, py::ssize_t n) {
  if (obj.is_none()) return {};
  const Array a = vector(obj, what, n);
  const auto v = a.unchecked<1>();
  std::vector<double> out(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = v(i);
  return out;
}

learn::Dataset dataset(const py::handle& x, const py::handle& y, const py::handle& t, const py::handle& user,
                       const std::vector<std::string>* class_names) {
  const Array a = matrix(x, "X", 3);
  const auto v = a.unchecked<2>();
  Eigen::MatrixXd features(v.shape(0), 3);
  for (py::ssize_t i = 0; i < v.shape(0); ++i)
    for (py::ssize_t j = 0; j < 3; ++j) features(i, j) = v(i, j);
  const std::vector<std::string> labels = label_names(y, class_names);
  if (static_cast<py::ssize_t>(labels.size()) != v.shape(0))
    value_error("y: " + std::to_string(labels.size()) + " labels for " + std::to_string(v.shape(0)) + " rows of X");
  try {
    return learn::make_dataset(features, labels, optional_column(user, "user", v.shape(0)),
                               optional_column(t, "t", v.shape(0)), class_names);
  } catch (const std::invalid_argument& e) {
    value_error(e.what());
  }
}

// The rule of `sharc train`/`evaluate`: anything time-based runs on t or the row period dt.
void require_time(const learn::Dataset& d, double dt, const char* why) {
  if (!d.has_time() && !(dt > 0.0))
    value_error(std::string(why) + ": give t= (the time of each row [s]) or dt= (the row period [s])");
}

std::shared_ptr<PyModel> train(const py::handle& x, const py::handle& y, const py::object& class_names_obj,
                               const py::object& t, const py::object& user, const py::object& dt_obj,
                               const std::string& arch, const py::object& hidden, const std::string& activation,
                               int epochs, int batch_size, double learning_rate, double weight_decay,
                               double validation_fraction, int patience, bool balanced, std::uint64_t seed,
                               const py::object& memory_impulse, const py::object& memory_hold) {
  std::optional<std::vector<std::string>> class_names;
  if (!class_names_obj.is_none()) class_names = class_names_obj.cast<std::vector<std::string>>();
  const learn::Dataset d = dataset(x, y, t, user, class_names ? &*class_names : nullptr);
  if (d.class_names.size() < 2) value_error("y: only one class ('" + d.class_names.front() + "'): nothing to learn");
  learn::TrainOptions o;
  if (arch == "paper") learn::apply_arch(learn::Arch::Paper, o);
  else if (arch == "memory") learn::apply_arch(learn::Arch::Memory, o);
  else value_error("arch: '" + arch + "' is not one of paper (3-25-C on the three features), memory (with the direction memory)");
  if (!hidden.is_none()) {
    o.hidden = py::isinstance<py::int_>(hidden) ? std::vector<int>{hidden.cast<int>()} : hidden.cast<std::vector<int>>();
    if (o.hidden.empty() || o.hidden.size() > 8) value_error("hidden: expected 1 to 8 hidden layer widths");
    for (int h : o.hidden)
      if (h < 1 || h > 4096) value_error("hidden: widths must be in [1, 4096], got " + std::to_string(h));
  }
  if (!activation_from_string(activation, o.activation) || o.activation == Activation::Linear)
    value_error("activation: '" + activation + "' is not one of tanh, relu, sigmoid");
  if (!memory_impulse.is_none()) o.memory.impulse = memory_impulse.cast<double>();
  if (!memory_hold.is_none()) o.memory.hold_time = memory_hold.cast<double>();
  if (!(o.memory.impulse > 0.0) || !(o.memory.hold_time >= 0.0) || !std::isfinite(o.memory.impulse) ||
      !std::isfinite(o.memory.hold_time))
    value_error("memory_impulse must be > 0 [N s] and memory_hold >= 0 [s]");
  o.max_epochs = epochs;
  o.batch_size = batch_size;
  o.learning_rate = learning_rate;
  o.weight_decay = weight_decay;
  o.validation_fraction = validation_fraction;
  o.patience = patience;
  o.balance_classes = balanced;
  o.seed = seed;
  const double dt = dt_obj.is_none() ? 0.0 : dt_obj.cast<double>();
  if (o.direction_memory) require_time(d, dt, "arch 'memory' computes the direction memory in time");
  o.stream.default_dt = dt;
  learn::TrainResult r;
  {
    py::gil_scoped_release release;
    r = learn::train_mlp(d, o);  // std::invalid_argument for options out of range: ValueError
  }
  nlohmann::json prov = learn::training_provenance(d, r, o.seed, arch, "sharc.learn.train");
  prov["data"] = "<arrays>";
  return std::make_shared<PyModel>(std::move(r.model), std::move(prov), "<trained>");
}

py::object evaluate(const PyModel& model, const py::handle& x, const py::handle& y, const py::object& dt_obj,
                    const py::object& t, const py::object& user, const py::object& config, const py::object& splice,
                    std::uint64_t splice_seed) {
  const learn::Dataset d = dataset(x, y, t, user, &model.model.class_names);
  const PyConfig cfg = PyConfig::from(config);
  learn::StreamOptions so;
  so.intention = cfg.config.intention;
  so.default_dt = dt_obj.is_none() ? 0.0 : dt_obj.cast<double>();
  so.max_gap = cfg.config.safety.max_dt;
  require_time(d, so.default_dt, "evaluate streams the rows in time");
  std::optional<learn::SpliceOptions> sp;
  if (!splice.is_none()) {
    const auto range = splice.cast<std::pair<double, double>>();
    if (!(std::isfinite(range.first) && std::isfinite(range.second) && range.first > 0.0 && range.second >= range.first &&
          range.second <= 3600.0))
      value_error("splice: expected (min, max) seconds with 0 < min <= max <= 3600");
    sp = learn::SpliceOptions{range.first, range.second, splice_seed};
  }
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    const learn::StreamReport block = learn::evaluate_stream(model.model, d, so);
    j = block.to_json();
    j["labels"] = block.per_sample.labels();
    if (sp) {
      const learn::StreamReport spliced = learn::evaluate_stream(model.model, learn::splice(d, *sp, so), so);
      j["spliced"] = spliced.to_json();
      j["spliced"]["chunk_seconds"] = {sp->min_s, sp->max_s};
      j["spliced"]["seed"] = sp->seed;
      j["spliced_streamed_accuracy"] = spliced.streamed.accuracy();
    }
  }
  j["posterior_time_constant"] = so.intention.posterior_time_constant;
  j["dt"] = d.has_time() ? nlohmann::json("t column") : nlohmann::json(so.default_dt);
  return to_python(j);
}

py::dict generate(int users, std::uint64_t seed, std::size_t samples, double rate, int first_user,
                  const py::object& config, const py::object& model_obj) {
  // The whole document: its core sections and the simulated users' population (`operator`).
  io::ConfigDocument doc;
  if (py::isinstance<PyConfig>(config)) doc = io::parse_yaml(config.cast<const PyConfig&>().to_yaml(false), "");
  else doc = config_document(config);
  const ControllerConfig controller = io::controller_config(doc);
  const sim::UserPopulation population = sim::population_config(doc);
  const std::optional<MlpModel> model = optional_model(model_obj);
  sim::DatasetOptions o;
  o.population = population;
  o.users = users;
  o.first_user = first_user;
  o.seed = seed;
  o.samples = samples;
  o.sample_rate = rate;
  // The CLI's bounds (sharc generate --users, --first-user, --samples).
  if (users < 1 || users > 100000) value_error("users: must be in [1, 100000]");
  if (first_user < 0 || first_user > 1000000000) value_error("first_user: must be in [0, 1000000000]");
  if (samples > 100000000) value_error("samples: must be at most 100000000");
  if (o.samples < static_cast<std::size_t>(o.users) * sim::kNumIntentions)
    value_error("samples: must be at least 4 per user (one per class)");
  std::vector<sim::DatasetRow> rows;
  {
    py::gil_scoped_release release;
    rows = sim::generate_dataset(controller, model, o);
  }
  std::vector<std::string> labels;
  labels.reserve(rows.size());
  for (const auto& r : rows) labels.emplace_back(sim::to_string(r.label));
  const std::vector<std::string> class_names = learn::class_names_of(labels);
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> x({n, py::ssize_t{3}}), t(n);
  py::array_t<std::int64_t> y(n), user(n);
  auto xv = x.mutable_unchecked<2>();
  auto tv = t.mutable_unchecked<1>();
  auto yv = y.mutable_unchecked<1>();
  auto uv = user.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    xv(i, 0) = r.features.force_norm;
    xv(i, 1) = r.features.angle;
    xv(i, 2) = r.features.distance;
    tv(i) = r.t;
    uv(i) = r.user;
    yv(i) = std::find(class_names.begin(), class_names.end(), labels[static_cast<std::size_t>(i)]) - class_names.begin();
  }
  py::dict d;
  d["X"] = x;
  d["y"] = y;
  d["class_names"] = class_names;
  d["user"] = user;
  d["t"] = t;
  return d;
}

}  // namespace

void bind_learn(py::module_& m) {
  m.doc() = "Training and evaluation of the intention classifier on arrays (sharc train, evaluate, generate).";
  m.def("train", &train, py::arg("X"), py::arg("y"), py::kw_only(), py::arg("class_names") = py::none(),
        py::arg("t") = py::none(), py::arg("user") = py::none(), py::arg("dt") = py::none(), py::arg("arch") = "memory",
        py::arg("hidden") = py::none(), py::arg("activation") = "tanh", py::arg("epochs") = 200,
        py::arg("batch_size") = 64, py::arg("learning_rate") = 3e-3, py::arg("weight_decay") = 1e-5,
        py::arg("validation_fraction") = 0.15, py::arg("patience") = 20, py::arg("balanced") = false,
        py::arg("seed") = 1, py::arg("memory_impulse") = py::none(), py::arg("memory_hold") = py::none(),
        R"doc(Trains the intention classifier by backpropagation (learn/trainer.hpp; `sharc train`) and returns a sharc.Model.

X: (n, 3) features force_norm [N], angle [rad], distance [m], rows in time order; y: a label per row,
by name ('accompany', ...) or as indices into class_names. arch: 'memory' (the default of `sharc train`:
the features and the direction memory, which needs t= per row [s] or the row period dt= [s]) or 'paper'
(the paper's 3-25-C on the features alone). user: an id per row (a change restarts the stream).
The other options are those of `sharc train` (hidden widths, epochs, batch_size, learning_rate, ...);
deterministic for a given seed.)doc");
  m.def("evaluate", &evaluate, py::arg("model"), py::arg("X"), py::arg("y"), py::kw_only(), py::arg("dt") = py::none(),
        py::arg("t") = py::none(), py::arg("user") = py::none(), py::arg("config") = py::none(),
        py::arg("splice") = py::none(), py::arg("splice_seed") = 1,
        R"doc(Evaluates a model on labelled rows streamed in order through the controller's own intention code,
as `sharc evaluate --json` does, and returns its figures as a dict: accuracy, balanced_accuracy,
streamed_accuracy (through the posterior filter), ece, decision latency quantiles, mode switches per
minute, confusions and recalls, labels. dt= (row period [s]) or t= (per row) is required; config
gives the posterior filter (intention section) and the stream gap (safety.max_dt). splice=(min, max)
also evaluates the spliced stream (chunks of min-max seconds per class, shuffled with splice_seed).)doc");
  m.def("generate", &generate, py::kw_only(), py::arg("users") = 10, py::arg("seed") = 1, py::arg("samples") = 10000,
        py::arg("rate") = 100.0, py::arg("first_user") = 0, py::arg("config") = py::none(), py::arg("model") = py::none(),
        R"doc(A labelled dataset from simulated users acting out each class in closed loop with the real controller
(sim/dataset.hpp; `sharc generate`), as arrays: X (n, 3) force_norm, angle, distance; y (indices into
class_names); class_names; user; t [s]. config: a path, a dict (its operator section sets the users'
population), a sharc.Config or None. model: run this classifier in the loop (the robot then reacts as
online). Deterministic for a given seed.)doc");
}

}  // namespace sharc::python
