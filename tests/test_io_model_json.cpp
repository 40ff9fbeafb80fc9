#include "io/error.hpp"
#include "io/model_json.hpp"
#include "sharc/features.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace sharc;
using namespace sharc::io;

namespace {
MlpModel small() {
  MlpModel m;
  DenseLayer h;
  h.weights = Eigen::MatrixXd::Constant(4, 3, 0.25);
  h.bias = Eigen::VectorXd::LinSpaced(4, -1, 1);
  DenseLayer o;
  o.weights = Eigen::MatrixXd::Constant(2, 4, -0.5);
  o.bias = Eigen::VectorXd::Zero(2);
  o.activation = Activation::Linear;
  m.layers = {h, o};
  m.input_mean = Eigen::Vector3d(1, 2, 3);
  m.input_std = Eigen::Vector3d(1, 1, 2);
  m.class_names = {"coinciding", "opposite"};
  return m;
}
void expect_error(const std::string& text, const std::string& fragment) {
  try {
    (void)parse_model(text, "m.json");
    FAIL() << "expected an error for: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(ModelJson, RoundTripsExactly) {
  const auto path = std::filesystem::temp_directory_path() / "sharc_model_roundtrip.json";
  save_model(path, small(), {{"seed", 3}});
  const ModelFile f = load_model(path);
  std::filesystem::remove(path);
  EXPECT_EQ(f.model.class_names, small().class_names);
  EXPECT_TRUE(f.model.layers[0].weights.isApprox(small().layers[0].weights));
  EXPECT_EQ(f.model.layers[1].activation, Activation::Linear);
  EXPECT_EQ(f.provenance["seed"], 3);
}

TEST(ModelJson, BadFilesNameThePlace) {
  const std::string good = model_to_json(small()).dump();
  expect_error("{\"layers\": [", "m.json:1:");
  expect_error("[]", "expected a JSON object");
  auto j = model_to_json(small());
  j.erase("input_std");
  expect_error(j.dump(), "input_std: missing");
  j = model_to_json(small());
  j["layers"][0]["bias"] = {1, 2};
  expect_error(j.dump(), "layers[0].bias");
  j = model_to_json(small());
  j["layers"][1]["weights"][1] = {1, 2};
  expect_error(j.dump(), "layers[1].weights[1]");
  j = model_to_json(small());
  j["layers"][0]["activation"] = "swish";
  expect_error(j.dump(), "layers[0].activation");
  j = model_to_json(small());
  j["layers"][0]["weights"][0][0] = "x";
  expect_error(j.dump(), "layers[0].weights[0][0]: expected a number");
  j = model_to_json(small());
  j["class_names"] = {"a"};
  expect_error(j.dump(), "class_names");
  expect_error("{\"class_names\":[\"a\",\"b\"],\"input_mean\":[0],\"input_std\":[1],\"layers\":[{\"activation\":"
               "\"linear\",\"weights\":[[1e999]],\"bias\":[0]}]}",
               "m.json");
}

namespace {
MlpModel with_memory() {
  MlpModel m = small();
  m.layers[0].weights = Eigen::MatrixXd::Constant(4, 5, 0.125);
  m.input_mean = Eigen::VectorXd::Zero(5);
  m.input_std = Eigen::VectorXd::Ones(5);
  m.feature_names = {"force_norm", "angle", "distance", "direction_memory_cos", "direction_memory_sin"};
  m.memory = DirectionMemoryConfig{3.5, 0.25};
  return m;
}
}  // namespace

TEST(ModelJson, Version2CarriesNamedInputsAndTheDirectionMemory) {
  const nlohmann::json j = model_to_json(with_memory());
  EXPECT_EQ(j["version"], 2);
  EXPECT_EQ(j["direction_memory"]["impulse"], 3.5);
  EXPECT_EQ(model_to_json(small()).count("direction_memory"), 0u);  // only when it is read
  const ModelFile f = parse_model(j.dump(), "m.json");
  EXPECT_EQ(f.model.feature_names, with_memory().feature_names);
  EXPECT_DOUBLE_EQ(f.model.memory.impulse, 3.5);
  EXPECT_DOUBLE_EQ(f.model.memory.hold_time, 0.25);
  EXPECT_EQ(f.model.num_inputs(), 5u);
}

TEST(ModelJson, Version1FilesStillLoad) {
  // A file as sharc wrote it before version 2 (and one without a version).
  nlohmann::json j = model_to_json(small());
  j["version"] = 1;
  const ModelFile f = parse_model(j.dump(), "old.json");
  EXPECT_EQ(f.model.num_inputs(), 3u);
  j.erase("version");
  EXPECT_EQ(parse_model(j.dump(), "older.json").model.num_inputs(), 3u);
  // The bundled-by-then format: version 1 cannot carry a memory or other inputs.
  nlohmann::json v1m = model_to_json(with_memory());
  v1m["version"] = 1;
  expect_error(v1m.dump(), "needs \"version\": 2");
  v1m.erase("direction_memory");
  expect_error(v1m.dump(), "in this order (version 1)");
}

TEST(ModelJson, InputsAreCheckedByName) {
  nlohmann::json j = model_to_json(with_memory());
  j["feature_names"][3] = "force_rate";
  expect_error(j.dump(), "feature_names: [force_norm, angle, distance, force_rate, direction_memory_sin], but sharc "
                         "models read [force_norm, angle, distance], [force_norm, angle, distance, direction_memory_cos");
  j = model_to_json(with_memory());
  j["feature_names"][3] = "direction_memory_sin";
  j["feature_names"][4] = "direction_memory_cos";
  expect_error(j.dump(), "in this order");
  j = model_to_json(with_memory());
  j.erase("feature_names");
  expect_error(j.dump(), "feature_names: missing");
  j = model_to_json(small());
  j["direction_memory"] = {{"impulse", 2.0}, {"hold_time", 0.2}};
  expect_error(j.dump(), "direction_memory: given, but the model does not read the direction memory");
  j = model_to_json(with_memory());
  j["direction_memory"]["impulse"] = -1.0;
  expect_error(j.dump(), "direction_memory.impulse: must be > 0");
  j = model_to_json(with_memory());
  j["direction_memory"].erase("hold_time");
  expect_error(j.dump(), "direction_memory.hold_time: missing");
}

namespace {
MlpModel with_rich_inputs() {
  MlpModel m = small();
  m.layers[0].weights = Eigen::MatrixXd::Constant(4, kNumRichInputs, 0.125);
  m.input_mean = Eigen::VectorXd::Zero(kNumRichInputs);
  m.input_std = Eigen::VectorXd::Ones(kNumRichInputs);
  m.feature_names.assign(kRichInputNames.begin(), kRichInputNames.end());
  m.memory = DirectionMemoryConfig{1.5, 0.3};
  return m;
}
}  // namespace

TEST(ModelJson, RichModelsNameTheirInputsAndAreRefusedInAnotherOrder) {
  const ModelFile f = parse_model(model_to_json(with_rich_inputs()).dump(), "m.json");
  EXPECT_EQ(f.model.feature_names, with_rich_inputs().feature_names);
  EXPECT_EQ(f.model.memory.impulse, 1.5);  // a rich model reads the direction memory too
  EXPECT_EQ(f.model.memory.hold_time, 0.3);
  nlohmann::json j = model_to_json(with_rich_inputs());
  j["feature_names"][5] = "force_rate_across";
  j["feature_names"][6] = "force_rate_along";
  expect_error(j.dump(), "velocity_along, velocity_across, push_age] in this order");
  // Ten inputs named as five: refused by count.
  j = model_to_json(with_rich_inputs());
  j["feature_names"] = {"force_norm", "angle", "distance", "direction_memory_cos", "direction_memory_sin"};
  expect_error(j.dump(), "feature_names names 5");
}
