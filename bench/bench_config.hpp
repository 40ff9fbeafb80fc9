#pragma once
// The controller as the CLI runs it: config/default.yaml and models/default.json when the tool layers
// are built and the files exist; otherwise the same values set in code and a random 3-25-4 model.
#include "bench_common.hpp"

#ifdef SHARC_BENCH_HAVE_TOOLS
#include "io/config_yaml.hpp"
#include "io/model_json.hpp"
#endif

#include <cstdlib>
#include <filesystem>
#include <string>

namespace sharc::bench {

//! Vector width of the kernels under test: 0 (the widest), or 2, 4, 8 from `--sharc_simd_width=N`.
inline int& simd_width() {
  static int width = 0;
  return width;
}

//! The shipped configuration (config/default.yaml, which is the code's defaults), at simd_width().
inline ControllerConfig default_config() {
  ControllerConfig c;
  c.intention.simd_width = simd_width();
  return c;
}

struct BenchModel {
  MlpModel model;
  std::string source;  // "models/default.json" or "builtin-random-3-25-4"
};

//! models/default.json, or the model file named by SHARC_BENCH_MODEL (to time another recogniser, e.g.
//! the paper's 3-25-4 against the default, with the same binary in the same run).
inline BenchModel default_model() {
#ifdef SHARC_BENCH_HAVE_TOOLS
  if (const char* path = std::getenv("SHARC_BENCH_MODEL"); path != nullptr && *path != '\0')
    return {io::load_model(path).model, path};
  const std::filesystem::path json = std::filesystem::path(SHARC_SOURCE_DIR) / "models/default.json";
  if (std::filesystem::exists(json)) return {io::load_model(json).model, "models/default.json"};
#endif
  return {random_model(), "builtin-random-3-25-4"};
}

//! A recogniser on the rich inputs (kRichInputNames): the model file named by SHARC_BENCH_RICH_MODEL, or
//! random weights 10-25-4 (its cost is the layout's, whatever the weights).
inline BenchModel rich_model() {
#ifdef SHARC_BENCH_HAVE_TOOLS
  if (const char* path = std::getenv("SHARC_BENCH_RICH_MODEL"); path != nullptr && *path != '\0')
    return {io::load_model(path).model, path};
#endif
  MlpModel m = random_model();
  Rng rng(11);
  DenseLayer& first = m.layers.front();
  first.weights.conservativeResize(Eigen::NoChange, static_cast<Eigen::Index>(kNumRichInputs));
  for (Eigen::Index r = 0; r < first.weights.rows(); ++r)
    for (Eigen::Index c = 3; c < first.weights.cols(); ++c) first.weights(r, c) = rng.uniform(-0.4, 0.4);
  m.input_mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(kNumRichInputs));
  m.input_std = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(kNumRichInputs));
  m.input_mean.head(3) = Eigen::Vector3d(5.0, 1.5, 0.03);
  m.input_std.head(3) = Eigen::Vector3d(4.0, 1.0, 0.04);
  m.feature_names.assign(kRichInputNames.begin(), kRichInputNames.end());
  return {m, "builtin-random-10-25-4"};
}

}  // namespace sharc::bench
