#pragma once
#include "bindings.hpp"

#include "sharc/mlp.hpp"

#include <memory>

namespace sharc::python {

//! sharc.Model: a classifier as in a model file, ready for inference.
struct PyModel {
  MlpModel model;
  nlohmann::json provenance = nlohmann::json::object();
  std::string source;  //!< path, "<json>", "<trained>"
  std::shared_ptr<const MlpClassifier> classifier;  //!< validated, packed weights

  PyModel(MlpModel m, nlohmann::json prov, std::string src);
  [[nodiscard]] bool reads_memory() const;
};

//! A Model, a path or None as an optional model (None: no intention estimation).
[[nodiscard]] std::optional<MlpModel> optional_model(const py::handle& obj, std::string* source = nullptr);

}  // namespace sharc::python
