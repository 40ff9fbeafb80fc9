#include "io/model_json.hpp"

#include "io/atomic_file.hpp"
#include "io/error.hpp"
#include "sharc/config_error.hpp"
#include "sharc/features.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

namespace sharc::io {

using nlohmann::json;

namespace {

struct Reader {
  const std::string& file;
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw InputError(file, 0, 0, path + ": " + message);
  }
  const json& member(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) fail(path.empty() ? key : path + "." + key, "missing");
    return obj.at(key);
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "not finite");
    return v;
  }
  Eigen::VectorXd vector(const json& j, const std::string& path, std::size_t max_size) const {
    if (!j.is_array()) fail(path, "expected an array of numbers");
    if (j.size() > max_size) fail(path, "has " + std::to_string(j.size()) + " entries, at most " + std::to_string(max_size) + " allowed");
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = number(j[i], path + "[" + std::to_string(i) + "]");
    return v;
  }
  std::vector<std::string> strings(const json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, "expected an array of strings");
    if (j.size() > 64) fail(path, "too many entries");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_string()) fail(path + "[" + std::to_string(i) + "]", "expected a string");
      out.push_back(j[i].get<std::string>());
    }
    return out;
  }
};

constexpr std::size_t kMaxWidth = 4096;
constexpr std::size_t kMaxLayers = 64;

// The document, or an InputError with the line and column of a syntax error.
json parse_document(const std::string& text, const std::string& name) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Turn the byte offset into line and column.
    long line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') { ++line; col = 1; } else { ++col; }
    }
    std::string msg = e.what();
    const auto p = msg.find("syntax error");
    throw InputError(name, line, col, "JSON " + (p == std::string::npos ? msg : msg.substr(p)));
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    throw InputError(name, 0, 0, std::string("JSON: ") + e.what());
  }
}

// Version 1: the paper's three inputs. Version 2: also the inputs with the direction memory, and its
// parameters.
int read_version(const Reader& r, const json& j) {
  if (!j.contains("version")) return 1;
  if (!j["version"].is_number_integer() || j["version"].get<long long>() < 1 ||
      j["version"].get<long long>() > kModelVersion)
    r.fail("version", "unsupported version (this build reads versions 1 to " + std::to_string(kModelVersion) + ")");
  return j["version"].get<int>();
}

// layers[l]: its activation, a rectangular weight matrix and a bias.
DenseLayer read_layer(const Reader& r, const json& lj, const std::string& path) {
  if (!lj.is_object()) r.fail(path, "expected an object");
  DenseLayer layer;
  const json& act = r.member(lj, path, "activation");
  if (!act.is_string() || !activation_from_string(act.get<std::string>(), layer.activation))
    r.fail(path + ".activation", "expected one of tanh, relu, sigmoid, linear");
  const json& w = r.member(lj, path, "weights");
  if (!w.is_array() || w.empty() || w.size() > kMaxWidth) r.fail(path + ".weights", "expected 1 to 4096 rows");
  const std::size_t cols = w[0].is_array() ? w[0].size() : 0;
  if (cols == 0 || cols > kMaxWidth) r.fail(path + ".weights[0]", "expected 1 to 4096 numbers");
  layer.weights.resize(static_cast<Eigen::Index>(w.size()), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < w.size(); ++i) {
    const std::string rp = path + ".weights[" + std::to_string(i) + "]";
    const Eigen::VectorXd row = r.vector(w[i], rp, kMaxWidth);
    if (static_cast<std::size_t>(row.size()) != cols)
      r.fail(rp, "has " + std::to_string(row.size()) + " numbers, row 0 has " + std::to_string(cols));
    layer.weights.row(static_cast<Eigen::Index>(i)) = row.transpose();
  }
  layer.bias = r.vector(r.member(lj, path, "bias"), path + ".bias", kMaxWidth);
  return layer;
}

std::vector<DenseLayer> read_layers(const Reader& r, const json& j) {
  const json& layers = r.member(j, "", "layers");
  if (!layers.is_array() || layers.empty()) r.fail("layers", "expected a non-empty array");
  if (layers.size() > kMaxLayers) r.fail("layers", "more than " + std::to_string(kMaxLayers) + " layers");
  std::vector<DenseLayer> out;
  for (std::size_t l = 0; l < layers.size(); ++l) out.push_back(read_layer(r, layers[l], "layers[" + std::to_string(l) + "]"));
  return out;
}

// MlpModel::validate()'s error, located in the file.
void validate(const Reader& r, const MlpModel& m) {
  try {
    m.validate();
  } catch (const ConfigError& e) {
    std::string field = e.field();
    if (field.rfind("model.", 0) == 0) field = field.substr(6);
    const std::string what = e.what();
    r.fail(field, what.substr(what.find(": ") + 2));
  }
}

// The inputs by name, in order: a model trained on another order would otherwise be fed swapped inputs.
// Every consumer feeds the model to the controller, which computes exactly these; saying so here names
// the file (the controller's own check cannot).
void read_feature_names(const Reader& r, const json& j, int version, MlpModel& m) {
  if (m.num_inputs() != kNumFeatures && m.num_inputs() != kNumMemoryInputs && m.num_inputs() != kNumRichInputs)
    r.fail("layers[0].weights", "the model reads " + std::to_string(m.num_inputs()) + " inputs; sharc models read " +
                                    std::to_string(kNumFeatures) + " (" + feature_list() + "), " +
                                    std::to_string(kNumMemoryInputs) + " (" + feature_list(true) + ") or " +
                                    std::to_string(kNumRichInputs) + " (" + feature_list(InputLayout::Rich) + ")");
  m.feature_names = r.strings(r.member(j, "", "feature_names"), "feature_names");
  bool memory = false;
  if (!known_model_inputs(m.feature_names, memory) || (memory && version < 2)) {
    std::string got;
    for (const auto& n : m.feature_names) got += (got.empty() ? "" : ", ") + n;
    r.fail("feature_names", "[" + got + "], but sharc models read [" + feature_list() + "]" +
                                (version < 2 ? " in this order (version 1)"
                                             : ", [" + feature_list(true) + "] or [" +
                                                   feature_list(InputLayout::Rich) + "] in this order"));
  }
  if (m.num_inputs() != m.feature_names.size())
    r.fail("layers[0].weights", "the model reads " + std::to_string(m.num_inputs()) + " inputs but feature_names names " +
                                    std::to_string(m.feature_names.size()));
  if (!memory && j.contains("direction_memory"))
    r.fail("direction_memory", "given, but the model does not read the direction memory");
}

}  // namespace

ModelFile parse_model(const std::string& text, const std::string& name) {
  const json j = parse_document(text, name);
  const Reader r{name};
  if (!j.is_object()) r.fail("(root)", "expected a JSON object");
  if (j.contains("format") && j["format"] != "sharc-mlp") r.fail("format", "expected \"sharc-mlp\"");
  const int version = read_version(r, j);

  ModelFile out;
  MlpModel& m = out.model;
  m.class_names = r.strings(r.member(j, "", "class_names"), "class_names");
  m.input_mean = r.vector(r.member(j, "", "input_mean"), "input_mean", kMaxWidth);
  m.input_std = r.vector(r.member(j, "", "input_std"), "input_std", kMaxWidth);
  m.layers = read_layers(r, j);
  if (j.contains("direction_memory")) {
    if (version < 2) r.fail("direction_memory", "needs \"version\": 2");
    const json& dm = j["direction_memory"];
    if (!dm.is_object()) r.fail("direction_memory", "expected an object");
    m.memory.impulse = r.number(r.member(dm, "direction_memory", "impulse"), "direction_memory.impulse");
    m.memory.hold_time = r.number(r.member(dm, "direction_memory", "hold_time"), "direction_memory.hold_time");
  }
  if (j.contains("provenance")) out.provenance = j["provenance"];
  validate(r, m);
  read_feature_names(r, j, version, m);
  return out;
}

ModelFile load_model(const std::filesystem::path& path) { return parse_model(read_text_file(path), path.string()); }

json model_to_json(const MlpModel& m, const json& provenance) {
  auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  json j;
  j["format"] = "sharc-mlp";
  j["version"] = kModelVersion;
  j["feature_names"] = m.feature_names.empty() ? std::vector<std::string>(kFeatureNames.begin(), kFeatureNames.end())
                                               : m.feature_names;
  bool memory = false;
  if (known_model_inputs(m.feature_names, memory) && memory)
    j["direction_memory"] = {{"impulse", m.memory.impulse}, {"hold_time", m.memory.hold_time}};
  j["class_names"] = m.class_names;
  j["input_mean"] = vec(m.input_mean);
  j["input_std"] = vec(m.input_std);
  j["layers"] = json::array();
  for (const auto& layer : m.layers) {
    json lj;
    lj["activation"] = std::string(to_string(layer.activation));
    lj["weights"] = json::array();
    for (Eigen::Index i = 0; i < layer.weights.rows(); ++i) lj["weights"].push_back(vec(layer.weights.row(i).transpose()));
    lj["bias"] = vec(layer.bias);
    j["layers"].push_back(lj);
  }
  if (!provenance.is_null()) j["provenance"] = provenance;
  return j;
}

void save_model(const std::filesystem::path& path, const MlpModel& model, const json& provenance) {
  write_file_atomically(path, model_to_json(model, provenance).dump(1) + "\n");
}

}  // namespace sharc::io
