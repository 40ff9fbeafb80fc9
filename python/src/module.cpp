// The sharc._core extension: the C++ library behind the `sharc` Python package (python/sharc).
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace sharc::python;
  m.doc() = "sharc: intention-aware shared admittance control (Cacace, Finzi, Lippiello 2018), the C++ core from Python.";
  m.attr("__version__") = SHARC_VERSION;
  make_exceptions(m);
  make_enums(m);
  bind_config(m);
  bind_model(m);
  bind_controller(m);
  py::module_ learn = m.def_submodule("learn");
  bind_learn(learn);
  py::module_ sim = m.def_submodule("sim");
  bind_sim(sim);
  m.def("data_dir", []() { return data_dir().string(); },
        "Where the bundled config/, models/ and data/ are: $SHARC_DATA_DIR, else the source tree sharc was built from.");
  m.attr("MAX_CANDIDATES") = sharc::kMaxCandidates;
  m.attr("FEATURE_NAMES") = py::make_tuple("force_norm", "angle", "distance");
}
