#pragma once
#include "bindings.hpp"

namespace sharc::python {

//! sharc.Config.
struct PyConfig {
  ControllerConfig config{};
  std::string source;

  [[nodiscard]] py::dict to_dict() const;
  [[nodiscard]] std::string to_yaml(bool comments) const;
  //! A Config, a dict, a path or None (the bundled default file) as a configuration.
  [[nodiscard]] static PyConfig from(const py::handle& obj);
};

}  // namespace sharc::python
