#include "io/error.hpp"
#include "io/model_json.hpp"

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
