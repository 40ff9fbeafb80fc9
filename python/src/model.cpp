// sharc.Model: load, save, inspect a classifier; posteriors of a batch; the model's inputs of a stream
// computed as the controller computes them.
#include "bindings.hpp"
#include "config.hpp"
#include "model.hpp"

#include "io/model_json.hpp"
#include "learn/dataset.hpp"
#include "learn/stream.hpp"
#include "sharc/features.hpp"
#include "sharc/intention.hpp"

namespace sharc::python {

using CArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

PyModel::PyModel(MlpModel m, nlohmann::json prov, std::string src)
    : model(std::move(m)), provenance(std::move(prov)), source(std::move(src)) {
  classifier = std::make_shared<const MlpClassifier>(model);
  if (!provenance.is_object()) provenance = nlohmann::json::object();
}

bool PyModel::reads_memory() const { return learn::reads_memory(model); }

std::optional<MlpModel> optional_model(const py::handle& obj, std::string* source) {
  if (obj.is_none()) {
    if (source) *source = "";
    return std::nullopt;
  }
  if (py::isinstance<PyModel>(obj)) {
    const PyModel& m = obj.cast<const PyModel&>();
    if (source) *source = m.source;
    return m.model;
  }
  const auto path = to_path(obj, "model");
  if (source) *source = path.string();
  return io::load_model(path).model;
}

namespace {

py::array_t<double> matrix_to_numpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto v = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v(i, j) = m(i, j);
  return a;
}

py::array_t<double> vector_to_numpy(const Eigen::VectorXd& x) {
  py::array_t<double> a(static_cast<py::ssize_t>(x.size()));
  auto v = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < x.size(); ++i) v(i) = x[i];
  return a;
}

// The model's input rows, checked: n x num_inputs, finite.
CArray model_inputs_arg(const PyModel& m, const py::handle& x) {
  const auto n_in = static_cast<py::ssize_t>(m.model.num_inputs());
  const Array a = Array::ensure(x);
  if (a && a.ndim() == 2 && a.shape(1) == static_cast<py::ssize_t>(kNumFeatures) &&
      learn::input_layout(m.model) == InputLayout::Rich)
    value_error("X: this model reads the rich inputs (" + std::to_string(n_in) +
                " per row), which need the motion the controller saw: evaluate it with `sharc evaluate` on a "
                "recording or `sharc generate --features rich` rows, or pass all " + std::to_string(n_in) + " inputs per row");
  if (a && a.ndim() == 2 && a.shape(1) == static_cast<py::ssize_t>(kNumFeatures) && m.reads_memory())
    value_error("X: this model reads the direction memory (" + feature_list(true) +
                "); compute those inputs from the features with model.features(X, dt=...) first");
  const Array checked = matrix(x, "X", n_in, /*allow_row=*/true);
  require_finite(checked, "X");
  return CArray::ensure(checked);
}

py::array_t<double> posteriors(const PyModel& m, const py::handle& x) {
  const CArray in = model_inputs_arg(m, x);
  const auto n = static_cast<std::size_t>(in.shape(0));
  const std::size_t classes = m.model.num_classes();
  py::array_t<double> out({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(classes)});
  const double* src = in.data();
  double* dst = out.mutable_data();
  {
    py::gil_scoped_release release;
    MlpWorkspace ws = m.classifier->workspace();
    m.classifier->classify_batch(n, src, dst, classes, ws);
  }
  return out;
}

// The dataset a stream of features makes for the learning code (labels unused: the first class).
learn::Dataset feature_stream(const PyModel& m, const py::handle& x, const py::handle& t, const py::handle& user) {
  const Array a = matrix(x, "X", static_cast<py::ssize_t>(kNumFeatures));
  const auto rows = a.unchecked<2>();
  Eigen::MatrixXd features(rows.shape(0), 3);
  for (py::ssize_t i = 0; i < rows.shape(0); ++i)
    for (py::ssize_t j = 0; j < 3; ++j) features(i, j) = rows(i, j);
  std::vector<double> tv, uv;
  if (!t.is_none()) {
    const Array ta = vector(t, "t", rows.shape(0));
    tv.assign(ta.data(), ta.data() + ta.size());
  }
  if (!user.is_none()) {
    const Array ua = vector(user, "user", rows.shape(0));
    uv.assign(ua.data(), ua.data() + ua.size());
  }
  const std::vector<std::string> labels(static_cast<std::size_t>(rows.shape(0)), m.model.class_names.front());
  try {
    return learn::make_dataset(features, labels, uv, tv, &m.model.class_names);
  } catch (const std::invalid_argument& e) {
    value_error(std::string("X: ") + e.what());
  }
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<PyModel, std::shared_ptr<PyModel>>(m, "Model", R"doc(
An intention classifier (an MLP, Sec. 4) as stored in a model file (src/io/model_json.hpp).

Model.load(path) and Model.default() read one (sharc.InputError for a bad file, naming the JSON path);
sharc.learn.train(...) makes one. predict_proba(X) gives the class posteriors of a batch of model inputs
on the same vectorised kernels the controller runs; features(X, dt=...) computes those inputs from a
stream of features the way the controller does (for a model that reads the direction memory).
)doc")
      .def_static(
          "load",
          [](const py::handle& path) {
            const auto p = to_path(path, "path");
            io::ModelFile f = io::load_model(p);
            return std::make_shared<PyModel>(std::move(f.model), std::move(f.provenance), p.string());
          },
          py::arg("path"), "Reads a model file (JSON).")
      .def_static(
          "default",
          []() {
            const auto p = data_dir() / "models/default.json";
            io::ModelFile f = io::load_model(p);
            return std::make_shared<PyModel>(std::move(f.model), std::move(f.provenance), p.string());
          },
          "The bundled models/default.json (the model `sharc replay` and `sharc case-study` use by default).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& name) {
            io::ModelFile f = io::parse_model(text, name);
            return std::make_shared<PyModel>(std::move(f.model), std::move(f.provenance), name);
          },
          py::arg("text"), py::arg("name") = "<json>", "A model from the text of a model file.")
      .def("to_json", [](const PyModel& self) { return io::model_to_json(self.model, self.provenance).dump(1); },
           "The text of its model file.")
      .def(
          "save", [](const PyModel& self, const py::handle& path) { io::save_model(to_path(path, "path"), self.model, self.provenance); },
          py::arg("path"), "Writes the model file (atomically: a temporary file, then a rename).")
      .def("predict_proba", &posteriors, py::arg("X"),
           "Class posteriors (n, num_classes) of n model input rows X (n, num_inputs); a single row (num_inputs,) "
           "is one row. Unfiltered: the controller low-passes them over time (intention.posterior_time_constant).")
      .def(
          "predict",
          [](const PyModel& self, const py::handle& x) {
            const py::array_t<double> p = posteriors(self, x);
            const auto v = p.unchecked<2>();
            py::array_t<std::int64_t> out(v.shape(0));
            auto o = out.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < v.shape(0); ++i) {
              py::ssize_t best = 0;
              for (py::ssize_t k = 1; k < v.shape(1); ++k)
                if (v(i, k) > v(i, best)) best = k;
              o(i) = best;
            }
            return out;
          },
          py::arg("X"), "The most probable class of each row, as indices into class_names.")
      .def(
          "features",
          [](const PyModel& self, const py::handle& x, const py::object& dt, const py::object& t, const py::object& user,
             const py::object& config) {
            const PyConfig cfg = config.is_none() ? PyConfig{} : PyConfig::from(config);
            learn::Dataset d = feature_stream(self, x, t, user);
            learn::StreamOptions so;
            so.intention = cfg.config.intention;
            so.default_dt = dt.is_none() ? 0.0 : dt.cast<double>();
            so.max_gap = cfg.config.safety.max_dt;
            if (learn::input_layout(self.model) == InputLayout::Rich)
              value_error("features: this model reads the rich inputs (" + feature_list(InputLayout::Rich) +
                          "), which need each row's force, commanded velocity and path: stream a dataset or "
                          "recording with them through sharc evaluate");
            if (self.reads_memory() && !d.has_time() && !(so.default_dt > 0.0))
              value_error("features: this model reads the direction memory, computed in time: give t= (per row, [s]) "
                          "or dt= (the row period [s])");
            Eigen::MatrixXd inputs;
            {
              py::gil_scoped_release release;
              inputs = learn::model_inputs(d, self.reads_memory(), self.model.memory, so);
            }
            return matrix_to_numpy(inputs);
          },
          py::arg("X"), py::kw_only(), py::arg("dt") = py::none(), py::arg("t") = py::none(),
          py::arg("user") = py::none(), py::arg("config") = py::none(),
          "The model's input rows (n, num_inputs) of a stream of features X (n, 3: force_norm, angle, distance) in\n"
          "time order, as the controller computes them: the features themselves, plus the direction memory for a\n"
          "model that reads it (restarted at a gap above safety.max_dt, a change of user, or t not increasing).\n"
          "t: time per row [s], or dt: the row period [s].")
      .def_property_readonly("class_names", [](const PyModel& s) { return s.model.class_names; })
      .def_property_readonly("feature_names", [](const PyModel& s) { return s.model.feature_names; },
                             "The inputs by name, in order (sharc/features.hpp).")
      .def_property_readonly("num_inputs", [](const PyModel& s) { return s.model.num_inputs(); })
      .def_property_readonly("num_classes", [](const PyModel& s) { return s.model.num_classes(); })
      .def_property_readonly("reads_direction_memory", &PyModel::reads_memory)
      .def_property_readonly(
          "layers",
          [](const PyModel& s) {
            py::list l;
            for (const DenseLayer& layer : s.model.layers) {
              py::dict d;
              d["weights"] = matrix_to_numpy(layer.weights);
              d["bias"] = vector_to_numpy(layer.bias);
              d["activation"] = std::string(to_string(layer.activation));
              l.append(d);
            }
            return l;
          },
          "Copies of the layers: dicts of weights (outputs, inputs), bias and activation.")
      .def_property_readonly("input_mean", [](const PyModel& s) { return vector_to_numpy(s.model.input_mean); })
      .def_property_readonly("input_std", [](const PyModel& s) { return vector_to_numpy(s.model.input_std); })
      .def_property_readonly("provenance", [](const PyModel& s) { return to_python(s.provenance); },
                             "Free-form record of how it was made (data, seed, command, date).")
      .def_readonly("source", &PyModel::source)
      .def("__repr__", [](const PyModel& s) {
        std::string shape = std::to_string(s.model.num_inputs());
        for (const DenseLayer& l : s.model.layers) shape += "-" + std::to_string(l.weights.rows());
        std::string classes;
        for (const auto& c : s.model.class_names) classes += (classes.empty() ? "" : ", ") + c;
        return "sharc.Model(" + shape + ", classes [" + classes + "]" + (s.source.empty() ? "" : ", '" + s.source + "'") + ")";
      });

  m.def(
      "features",
      [](const py::handle& force, const py::handle& x_c, const py::handle& start, const py::handle& end) {
        const Array f = matrix(force, "force_base", 3, true);
        const auto n = f.shape(0);
        const auto rows = [&](const py::handle& obj, const char* what) {
          Array a = matrix(obj, what, 3, true);
          if (a.shape(0) != n && a.shape(0) != 1)
            value_error(std::string(what) + ": expected 1 or " + std::to_string(n) + " rows, got " + std::to_string(a.shape(0)));
          require_finite(a, what);
          return a;
        };
        require_finite(f, "force_base");
        const Array x = rows(x_c, "x_c"), s = rows(start, "start"), e = rows(end, "end");
        const auto fv = f.unchecked<2>(), xv = x.unchecked<2>(), sv = s.unchecked<2>(), ev = e.unchecked<2>();
        py::array_t<double> out({n, py::ssize_t{3}});
        auto o = out.mutable_unchecked<2>();
        const auto row = [](const auto& v, py::ssize_t i) {
          const py::ssize_t r = v.shape(0) == 1 ? 0 : i;
          return Vec3(v(r, 0), v(r, 1), v(r, 2));
        };
        for (py::ssize_t i = 0; i < n; ++i) {
          const Features ft = compute_features(row(fv, i), row(xv, i), Segment{row(sv, i), row(ev, i)});
          o(i, 0) = ft.force_norm;
          o(i, 1) = ft.angle;
          o(i, 2) = ft.distance;
        }
        return out;
      },
      py::arg("force_base"), py::arg("x_c"), py::arg("start"), py::arg("end"),
      "The classifier's features (Sec. 4) of the operator force force_base [N] at the compliant position x_c [m]\n"
      "against the planned segment start -> end [m], base frame: an array (n, 3) of force_norm [N],\n"
      "angle [rad] (between the force and the segment's direction, pi/2 when either is undefined) and distance\n"
      "[m] (from x_c to its closest point C_p on the segment). Every argument is (n, 3) or (3,) (the same for every row).");
}

}  // namespace sharc::python
