// Hostile files: malformed YAML configurations, model JSON and CSV streams. Every one must
// be refused with io::InputError reading "file:line:column: message" (line/column where the format
// has them, the JSON path for model contents), never another exception, a crash or a silent default;
// and a failed write must leave no file behind.
#include "io/atomic_file.hpp"
#include "io/config_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/model_json.hpp"
#include "io/replay.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

using namespace sharc;
using namespace sharc::io;
namespace fs = std::filesystem;

namespace {

// Runs `parse` and checks that it throws InputError whose text starts with `file` and contains
// `fragment`; `line` (0: any) is checked too. Any other exception fails the test.
void expect_input_error(const std::function<void()>& parse, const std::string& file, long line,
                        const std::string& fragment, const std::string& what_for) {
  try {
    parse();
    ADD_FAILURE() << what_for << ": accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file + ":", 0), 0u) << what_for << ": message does not name the file: " << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << what_for << ": " << msg;
    if (line > 0) {
      EXPECT_EQ(e.line(), line) << what_for << ": " << msg;
    }
    EXPECT_EQ(e.file(), file);
  } catch (const std::exception& e) {
    ADD_FAILURE() << what_for << ": threw something other than InputError: " << e.what();
  }
}

void yaml_error(const std::string& text, long line, const std::string& fragment) {
  expect_input_error([&] { (void)controller_config(parse_yaml(text, "h.yaml")); }, "h.yaml", line, fragment,
                     "YAML <<" + text + ">>");
}

void csv_error(const std::string& text, long line, const std::string& fragment) {
  expect_input_error(
      [&] {
        const CsvTable t = parse_csv(text, "h.csv", stream_schema());
        validate_stream(t);
      },
      "h.csv", line, fragment, "CSV <<" + text.substr(0, 200) + ">>");
}

void model_error(const std::string& text, const std::string& fragment) {
  expect_input_error([&] { (void)parse_model(text, "h.json"); }, "h.json", 0, fragment,
                     "JSON <<" + text.substr(0, 200) + ">>");
}

// A scratch directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / (std::string("sharc_hostile_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }
  fs::path write(const std::string& name, const std::string& content) const {
    std::ofstream(path_ / name, std::ios::binary) << content;
    return path_ / name;
  }

 private:
  fs::path path_;
};

// A valid 3-input, 2-class model as JSON text, for mutating.
nlohmann::json good_model() {
  return nlohmann::json::parse(R"({
    "format": "sharc-mlp", "version": 1,
    "feature_names": ["force_norm", "angle", "distance"],
    "class_names": ["coinciding", "opposite"],
    "input_mean": [0, 0, 0], "input_std": [1, 1, 1],
    "layers": [
      {"activation": "tanh", "weights": [[1, 0, 0], [0, 1, 0]], "bias": [0, 0]},
      {"activation": "linear", "weights": [[1, -1], [-1, 1]], "bias": [0, 0]}
    ]})");
}

const char* const kGoodStream = "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,1,0,0\n";

}  // namespace

// ---------------------------------------------------------------------------------------------------
// YAML configuration.

TEST(HostileYaml, SyntaxErrorsAreLocated) {
  yaml_error("safety:\n  force_limit: [140\n", 0, "YAML syntax");
  yaml_error("safety:\n  force_limit: 140\n   max_velocity: 0.2\n", 3, "YAML syntax");
  // An unterminated quote swallows the following lines into the value (yaml-cpp accepts it at EOF).
  yaml_error("safety:\n  force_limit: \"140\n  max_velocity: 2.0\n", 2, "is not a number");
  yaml_error("safety: {force_limit: 140\n", 2, "YAML syntax");
  yaml_error("safety:\n\tforce_limit: 140\n", 2, "YAML syntax");  // a tab is not indentation in YAML
  yaml_error("]\n", 1, "YAML syntax");
}

TEST(HostileYaml, UnknownKeysAndSectionsAreNamedAtTheirLine) {
  yaml_error("safety:\n  force_limt: 140\n", 2, "safety.force_limt: unknown key");
  yaml_error("period: 0.001\nsafty:\n  force_limit: 140\n", 2, "safty: unknown section");
  yaml_error("wrench:\n  tare: 10\n", 2, "unknown key (expected one of:");
}

TEST(HostileYaml, WrongTypesAreRefused) {
  yaml_error("safety:\n  force_limit: high\n", 2, "'high' is not a number");
  yaml_error("safety:\n  force_limit: [140]\n", 2, "expected a number");
  yaml_error("safety:\n  force_limit: {value: 140}\n", 2, "expected a number");
  yaml_error("safety:\n  workspace_min: [0, 0]\n", 2, "expected a list of 3 numbers");
  yaml_error("safety:\n  workspace_min: 0.1\n", 2, "expected a list of 3 numbers");
  yaml_error("safety:\n  workspace_min: [0, zero, 0]\n", 2, "safety.workspace_min[1]");
  yaml_error("shared:\n  enabled: maybe\n", 2, "is not true or false");
  yaml_error("wrench:\n  tare_samples: 1.5\n", 2, "is not an integer");
  yaml_error("wrench:\n  tare_samples: 99999999999999\n", 2, "is not an integer");  // overflows int
  yaml_error("wrench:\n  tare_samples: -1\n", 2, "wrench.tare_samples: must be in [0, 1000000]");
  yaml_error("targets:\n  max_candidates: 16\n", 2, "unknown key (expected one of: candidates, source, learned, predict");
  yaml_error("targets:\n  candidates: [0.5, 0.2, 0.3]\n", 2, "targets.candidates[0]");
  yaml_error("targets:\n  candidates: {a: 1}\n", 2, "expected a list");
  yaml_error("admittance:\n  rotation_enabled: [true, false]\n", 2, "expected a list of 3 booleans");
  yaml_error("wrench:\n  sensor_to_tool: [0, 0, 0, 2]\n", 2, "unit norm");
  yaml_error("intention:\n  behaviours: [opposite]\n", 2, "expected a mapping");
  yaml_error("intention:\n  behaviours:\n    opposite: [opposite]\n", 3, "expected a string");
  yaml_error("safety: 140\n", 1, "safety: expected a mapping");
  yaml_error("42\n", 1, "must be a YAML mapping");
  yaml_error("- safety\n", 1, "must be a YAML mapping");
}

TEST(HostileYaml, OutOfRangeValuesAreRefusedAtTheKey) {
  yaml_error("safety:\n  force_limit: 0\n", 2, "safety.force_limit");
  yaml_error("safety:\n  force_limit: -140\n", 2, "safety.force_limit");
  yaml_error("safety:\n  force_limit: .inf\n", 2, "must be finite");
  yaml_error("safety:\n  max_velocity: .nan\n", 2, "must be finite");
  yaml_error("safety:\n  max_velocity: 1e999\n", 2, "safety.max_velocity");
  yaml_error("safety:\n  force_limit: 140\n  release_force: 150\n", 3, "must be below safety.force_limit");
  yaml_error("period: 0.01\nsafety:\n  max_dt: 0.001\n", 3, "safety.max_dt");
  yaml_error("period: 1.0\n", 1, "period");
  yaml_error("period: 0\n", 1, "period");
  yaml_error("safety:\n  workspace_min: [0, 0, 1]\n  workspace_max: [1, 1, 0.5]\n", 2, "workspace_min[2]");
  yaml_error("admittance:\n  mass: [10, 0, 10]\n", 2, "admittance.mass[1]");
  yaml_error("admittance:\n  mass: [0.1, 10, 10]\n  damping: [255, 255, 255]\n", 3, "would oscillate");
  yaml_error("wrench:\n  tare_samples: 2000000\n", 2, "wrench.tare_samples");
  std::string many = "targets:\n  candidates:\n";
  for (int i = 0; i < 33; ++i) many += "    - [0.5, 0.1, 0.3]\n";
  yaml_error(many, 3, "targets.candidates: has 33 entries; at most 32");
  yaml_error("targets:\n  candidates: [[0.5, 0.1, 2000]]\n", 2, "targets.candidates[0][2]: must be in [-1000, 1000] [m]");
}

TEST(HostileYaml, DuplicateKeysAreRefusedNotSilentlyResolved) {
  // yaml-cpp keeps both entries and node[key] returns the first: without the check this file would run
  // with 100 N while its author reads 1000 N at the bottom.
  yaml_error("safety:\n  force_limit: 100\n  force_limit: 1000\n", 3, "duplicate key (first at line 2)");
  yaml_error("safety:\n  force_limit: 100\nsafety:\n  force_limit: 1000\n", 3, "safety: duplicate key");
  yaml_error("intention:\n  behaviours:\n    opposite: opposite\n    opposite: coinciding\n", 4,
             "intention.behaviours.opposite: duplicate key");
}

TEST(HostileYaml, ClassNamesLookingLikeIndicesDoNotEscapeAsAnotherException) {
  // A class mapped twice was located by walking the field path "intention.behaviours.x[abc]", where
  // std::stoul("abc") threw std::invalid_argument: `sharc replay` reported an internal error, exit 1.
  yaml_error("intention:\n  behaviours:\n    x: opposite\n    \"x[abc]\": opposite\n    \"x[abc]\": opposite\n", 5,
             "intention.behaviours.x[abc]: duplicate key");
  yaml_error("intention:\n  behaviours:\n    x: opposite\n    \"x[99999999999999999999999]\": opposite\n"
             "    \"x[99999999999999999999999]\": opposite\n",
             5, "duplicate key");
  yaml_error("intention:\n  behaviours:\n    \"\": opposite\n", 0, "intention.behaviours: a class name is empty");
}


TEST(HostileYaml, BinaryAndHugeDocumentsAreRefusedQuickly) {
  // yaml-cpp reports a NUL as "unknown escape character: ^D" or skips it in a comment: say what it is.
  const char nul_in_value[] = "safety:\n  force_limit: 1\0" "40\n";
  yaml_error(std::string(nul_in_value, sizeof nul_in_value - 1), 2, "2:17: NUL byte");
  const char nul_in_comment[] = "safety:\n  force_limit: 140 # \0\n";
  yaml_error(std::string(nul_in_comment, sizeof nul_in_comment - 1), 2, "2:22: NUL byte");
  yaml_error(std::string("\xff\xfe\x00\x01garbage", 11), 1, "1:3: NUL byte");
  yaml_error("\x01\x02\x03garbage\x7f\n", 1, "must be a YAML mapping");
  const std::string deep = "safety: " + std::string(50000, '[') + std::string(50000, ']') + "\n";
  const auto t0 = std::chrono::steady_clock::now();
  yaml_error(deep, 1, "YAML syntax");  // yaml-cpp's nesting guard, not a stack overflow
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  std::string many_keys;
  for (int i = 0; i < 50000; ++i) many_keys += "k" + std::to_string(i) + ": 1\n";
  const auto t1 = std::chrono::steady_clock::now();
  yaml_error(many_keys, 1, "k0: unknown section");
  EXPECT_LT(std::chrono::steady_clock::now() - t1, std::chrono::seconds(5));
}

TEST(HostileYaml, FilesThatAreNotFilesAreRefused) {
  TempDir dir;
  expect_input_error([&] { (void)load_yaml(dir.path()); }, dir.path().string(), 0, "is a directory",
                     "directory as config");  // once read as an empty file: silently the defaults
  expect_input_error([&] { (void)load_yaml(dir.path() / "missing.yaml"); }, (dir.path() / "missing.yaml").string(),
                     0, "cannot open", "missing config");
}

// ---------------------------------------------------------------------------------------------------
// Model JSON.

TEST(HostileModel, WrongSizesNameTheJsonPath) {
  auto j = good_model();
  j["layers"][0]["bias"] = {0, 0, 0};
  model_error(j.dump(), "layers[0].bias: has 3 values, expected 2");
  j = good_model();
  j["layers"][0]["weights"][1] = {0, 1};
  model_error(j.dump(), "layers[0].weights[1]: has 2 numbers, row 0 has 3");
  j = good_model();
  j["layers"][1]["weights"] = {{1, -1, 0}, {-1, 1, 0}};
  model_error(j.dump(), "layers[1].weights: has 3 inputs but the previous layer has 2 outputs");
  j = good_model();
  j["input_mean"] = {0, 0};
  model_error(j.dump(), "input_mean: has 2 values, expected 3");
  j = good_model();
  j["class_names"] = {"coinciding", "opposite", "accompany"};
  model_error(j.dump(), "class_names: has 3 names but the output layer has 2");
  j = good_model();
  j["feature_names"] = {"force_norm"};
  model_error(j.dump(), "feature_names");
  // The paper lists the features as force, distance, angle: a model trained in that order must be
  // refused, not fed swapped inputs; a file that does not name its inputs cannot be checked at all.
  j = good_model();
  j["feature_names"] = {"force_norm", "distance", "angle"};
  model_error(j.dump(), "feature_names: [force_norm, distance, angle], but sharc models read [force_norm, angle, distance]");
  j = good_model();
  j.erase("feature_names");
  model_error(j.dump(), "feature_names: missing");
  j = good_model();
  j["input_std"] = {1, 0, 1};
  model_error(j.dump(), "input_std[1]: must be finite and > 0");
  // A consistent model reading 4 inputs cannot drive the controller: refused here, where the file is known.
  j = good_model();
  j["layers"][0]["weights"] = {{1, 0, 0, 0}, {0, 1, 0, 0}};
  j["input_mean"] = {0, 0, 0, 0};
  j["input_std"] = {1, 1, 1, 1};
  j.erase("feature_names");
  model_error(j.dump(), "layers[0].weights: the model reads 4 inputs");
}

TEST(HostileModel, NonFiniteNumbersAreRefused) {
  model_error(R"({"class_names": ["a", "b"], "input_mean": [NaN, 0, 0]})", "h.json:1:");  // not JSON
  model_error(R"({"class_names": ["a", "b"], "input_mean": [Infinity, 0, 0]})", "h.json:1:");
  auto j = good_model();
  std::string text = j.dump();
  const std::string one = "[[1,0,0],";
  ASSERT_NE(text.find(one), std::string::npos);
  text.replace(text.find(one), one.size(), "[[1e999,0,0],");  // overflows a double
  model_error(text, "h.json");
  text.replace(text.find("1e999"), 5, "-1e999");
  model_error(text, "h.json");
  j = good_model();
  j["layers"][1]["bias"][0] = nullptr;
  model_error(j.dump(), "layers[1].bias[0]: expected a number");
}

TEST(HostileModel, MissingFieldsAreNamed) {
  for (const char* field : {"class_names", "input_mean", "input_std", "layers"}) {
    auto j = good_model();
    j.erase(field);
    model_error(j.dump(), std::string(field) + ": missing");
  }
  for (const char* field : {"activation", "weights", "bias"}) {
    auto j = good_model();
    j["layers"][1].erase(field);
    model_error(j.dump(), std::string("layers[1].") + field + ": missing");
  }
}

TEST(HostileModel, AbsurdSizesAreRefusedWithoutAllocatingThem) {
  // 10^6 rows of one weight each: refused by the row count before any matrix is sized.
  std::string rows = "[[0]";
  for (int i = 1; i < 1000000; ++i) rows += ",[0]";
  rows += "]";
  const std::string huge_rows = R"({"class_names": ["a", "b"], "input_mean": [0], "input_std": [1], "layers": [)"
                                R"({"activation": "linear", "bias": [0], "weights": )" + rows + "}]}";
  const auto t0 = std::chrono::steady_clock::now();
  model_error(huge_rows, "layers[0].weights: expected 1 to 4096 rows");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));

  std::string cols = "[[0";
  for (int i = 1; i < 1000000; ++i) cols += ",0";
  cols += "]]";
  model_error(R"({"class_names": ["a", "b"], "input_mean": [0], "input_std": [1], "layers": [)"
              R"({"activation": "linear", "bias": [0], "weights": )" + cols + "}]}",
              "layers[0].weights[0]: expected 1 to 4096 numbers");

  std::string means = "[0";
  for (int i = 1; i < 5000; ++i) means += ",0";
  means += "]";
  model_error(R"({"class_names": ["a", "b"], "input_std": [1], "layers": [], "input_mean": )" + means + "}",
              "input_mean: has 5000 entries, at most 4096 allowed");

  auto j = good_model();
  j["layers"] = nlohmann::json::array();
  for (int i = 0; i < 65; ++i) j["layers"].push_back(good_model()["layers"][0]);
  model_error(j.dump(), "layers: more than 64 layers");

  j = good_model();
  j["class_names"] = nlohmann::json::array();
  for (int i = 0; i < 100000; ++i) j["class_names"].push_back("c" + std::to_string(i));
  model_error(j.dump(), "class_names: too many entries");

  j = good_model();  // consistent, but more classes than the controller's fixed buffers hold
  j["class_names"] = {"a", "b", "c", "d", "e", "f", "g", "h", "i"};
  j["layers"][1]["weights"] = nlohmann::json::array();
  for (int i = 0; i < 9; ++i) j["layers"][1]["weights"].push_back({1, 0});
  j["layers"][1]["bias"] = std::vector<double>(9, 0.0);
  model_error(j.dump(), "class_names: the number of classes must be in [2, 8]");
}

TEST(HostileModel, WrongTypesAreRefused) {
  model_error("[]", "(root): expected a JSON object");
  model_error("42", "(root): expected a JSON object");
  model_error("\"model\"", "(root): expected a JSON object");
  auto j = good_model();
  j["format"] = "onnx";
  model_error(j.dump(), "format: expected \"sharc-mlp\"");
  j = good_model();
  j["format"] = 7;
  model_error(j.dump(), "format");
  j = good_model();
  j["version"] = 3;
  model_error(j.dump(), "version: unsupported version");
  j = good_model();
  j["version"] = 0;
  model_error(j.dump(), "version: unsupported version");
  j = good_model();
  j["version"] = "1";
  model_error(j.dump(), "version");
  j = good_model();
  j["layers"] = {{"activation", "tanh"}};
  model_error(j.dump(), "layers: expected a non-empty array");
  j = good_model();
  j["layers"] = nlohmann::json::array();
  model_error(j.dump(), "layers: expected a non-empty array");
  j = good_model();
  j["layers"][0] = "dense";
  model_error(j.dump(), "layers[0]: expected an object");
  j = good_model();
  j["layers"][0]["weights"] = 1.0;
  model_error(j.dump(), "layers[0].weights");
  j = good_model();
  j["layers"][0]["weights"] = {1, 2, 3};
  model_error(j.dump(), "layers[0].weights[0]");
  j = good_model();
  j["layers"][0]["weights"][0][2] = true;
  model_error(j.dump(), "layers[0].weights[0][2]: expected a number");
  j = good_model();
  j["layers"][0]["bias"] = "zeros";
  model_error(j.dump(), "layers[0].bias: expected an array of numbers");
  j = good_model();
  j["layers"][0]["activation"] = 3;
  model_error(j.dump(), "layers[0].activation: expected one of");
  j = good_model();
  j["class_names"] = {1, 2};
  model_error(j.dump(), "class_names[0]: expected a string");
  j = good_model();
  j["class_names"] = "coinciding,opposite";
  model_error(j.dump(), "class_names: expected an array of strings");
  j = good_model();
  j["class_names"] = {"same", "same"};
  model_error(j.dump(), "duplicates 'same'");
}

TEST(HostileModel, TruncatedFilesAreSyntaxErrorsWithLineAndColumn) {
  const std::string text = good_model().dump(2);
  // Every proper prefix of a valid file is invalid JSON (the object closes at the last byte).
  int tried = 0;
  for (std::size_t n = 0; n + 1 < text.size(); n += 7) {
    expect_input_error([&] { (void)parse_model(text.substr(0, n), "h.json"); }, "h.json", 0, "JSON",
                       "prefix of " + std::to_string(n) + " bytes");
    ++tried;
  }
  EXPECT_GT(tried, 20);
  try {
    (void)parse_model(text.substr(0, text.size() / 2), "h.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_GT(e.line(), 1);  // located in the text, not at 0
    EXPECT_GT(e.column(), 0);
  }
  model_error("", "h.json:1:1: JSON");
  const char nul_in_string[] = "{\"class_names\": [\"a\0b\"]}";
  model_error(std::string(nul_in_string, sizeof nul_in_string - 1), "h.json:1:");
  model_error("{\"class_names\": [\"\xff\xfe\"]}", "h.json:1:");  // invalid UTF-8
}

TEST(HostileModel, DeepNestingIsRefusedWithoutAStackOverflow) {
  model_error(std::string(100000, '[') + std::string(100000, ']'), "(root): expected a JSON object");
  std::string deep_objects;
  for (int i = 0; i < 100000; ++i) deep_objects += "{\"a\":";
  deep_objects += "1" + std::string(100000, '}');
  model_error(deep_objects, "class_names: missing");
}

TEST(HostileModel, FilesThatAreNotFilesAreRefused) {
  TempDir dir;
  expect_input_error([&] { (void)load_model(dir.path()); }, dir.path().string(), 0, "is a directory",
                     "directory as model");
}

// ---------------------------------------------------------------------------------------------------
// CSV streams.

TEST(HostileCsv, WrongColumnsAreNamed) {
  csv_error("t,x,y,z,fx,fy\n0,0,0,0,0,0\n", 1, "missing required column 'fz'");
  csv_error("t,x,y,z,fx,fy,fz,speed\n0,0.5,0,0.3,0,0,0,1\n", 1, "1:18: unexpected column 'speed'");
  csv_error("t,x,y,z,fx,fy,fz,fx\n0,0.5,0,0.3,0,0,0,0\n", 1, "duplicate column 'fx'");
  csv_error("t,x,,z,fx,fy,fz\n", 1, "empty column name");
  csv_error("t,x,y,z,fx,fy,fz,qx,qy\n0,0.5,0,0.3,0,0,0,0,0\n", 1, "columns qx,qy,qz,qw must appear together");
  csv_error("t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0\n", 2, "expected 7 values, found 6");
  csv_error("t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0,9\n", 2, "2:19: expected 7 values, found 8");
  csv_error("t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0,\n", 2, "expected 7 values, found 8");  // trailing comma
  csv_error("\xEF\xBB\xBFt,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n", 1, "1:1: unexpected column");  // a BOM
}

TEST(HostileCsv, NonNumbersAreLocatedToTheCell) {
  csv_error(std::string(kGoodStream) + "0.002,0.5,0,0.3,abc,0,0\n", 4, "4:17: column 'fx': 'abc' is not a number");
  for (const char* bad : {"1.2.3", "0x10", "1e", "--1", "1 2", "\"1\"", "1e999", "-1e999", "+", ""}) {
    csv_error(std::string(kGoodStream) + "0.002,0.5,0,0.3," + bad + ",0,0\n", 4, "column 'fx'");
  }
  for (const char* non_finite : {"nan", "NaN", "inf", "-inf", "infinity"}) {
    csv_error(std::string(kGoodStream) + "0.002,0.5,0,0.3," + non_finite + ",0,0\n", 4, "value is not finite");
  }
}

TEST(HostileCsv, EmptyAndHeaderOnlyFilesAreRefused) {
  csv_error("", 0, "empty file: no header line");
  csv_error("\n\n   \n", 0, "empty file: no header line");
  csv_error("# only a comment\n", 0, "empty file: no header line");
  csv_error("t,x,y,z,fx,fy,fz\n", 1, "no data rows after the header");
  csv_error("t,x,y,z,fx,fy,fz\n\n\n", 3, "no data rows after the header");
}

TEST(HostileCsv, VeryLongLinesAreRefusedAtTheirLine) {
  const std::string ok_line = "0.002,0.5,0,0.3,0,0," + std::string(kMaxCsvLine - 20, '0');
  ASSERT_EQ(ok_line.size(), kMaxCsvLine);
  EXPECT_NO_THROW((void)parse_csv(std::string(kGoodStream) + ok_line + "\n", "h.csv", stream_schema()));
  csv_error(std::string(kGoodStream) + ok_line + "0\n", 4, "line longer than 65536 bytes");
  csv_error(std::string(10 * 1024 * 1024, 'x'), 1, "line longer than");  // 10 MiB, no newline
}

TEST(HostileCsv, NulBytesAreLocated) {
  const char nul_in_header[] = "t,x,y,z,fx\0,fy,fz\n";
  csv_error(std::string(nul_in_header, sizeof nul_in_header - 1), 1, "1:11: NUL byte");
  std::string data = std::string(kGoodStream) + "0.002,0.5,0,0.3,1,0,0\n";
  data[data.size() - 4] = '\0';
  csv_error(data, 4, "4:19: NUL byte");
  csv_error(std::string(1000, '\0'), 1, "1:1: NUL byte");
}

TEST(HostileCsv, TimeMustIncreaseStrictly) {
  csv_error(std::string(kGoodStream) + "0.001,0.5,0,0.3,1,0,0\n", 4, "t must increase strictly");
  csv_error(std::string(kGoodStream) + "0.0005,0.5,0,0.3,1,0,0\n", 4, "t must increase strictly");
  csv_error("t,x,y,z,fx,fy,fz\n1,0.5,0,0.3,0,0,0\n# a comment is not allowed after the header\n", 3,
            "3:1: expected 7 values, found 1");
}

TEST(HostileCsv, OtherStreamChecks) {
  csv_error("t,x,y,z,fx,fy,fz,qx,qy,qz,qw\n0,0.5,0,0.3,0,0,0,0,0,0,2\n", 2, "quaternion qx,qy,qz,qw has norm 2");
  csv_error("t,x,y,z,fx,fy,fz,qx,qy,qz,qw\n0,0.5,0,0.3,0,0,0,0,0,0,0\n", 2, "has norm 0");
  csv_error("t,x,y,z,fx,fy,fz,age\n0,0.5,0,0.3,0,0,0,-0.1\n", 2, "age must be >= 0");
  csv_error("t,x,y,z,fx,fy,fz\r0,0.5,0,0.3,0,0,0\r", 1, "unexpected column");  // old Mac line ends
}

TEST(HostileCsv, FilesThatAreNotFilesAreRefused) {
  TempDir dir;
  expect_input_error([&] { (void)read_csv(dir.path(), stream_schema()); }, dir.path().string(), 0, "is a directory",
                     "directory as stream");
  expect_input_error([&] { (void)read_csv(dir.path() / "none.csv", stream_schema()); },
                     (dir.path() / "none.csv").string(), 0, "cannot open", "missing stream");
}

// ---------------------------------------------------------------------------------------------------
// Outputs: written completely or not at all.

TEST(HostileOutput, AnUncommittedAtomicFileLeavesNothing) {
  TempDir dir;
  const fs::path target = dir.path() / "out.csv";
  {
    AtomicFile f(target);
    f.stream() << "half a table";
    // destroyed without commit(), as when an exception unwinds past it
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir.path())) << "a temporary file was left behind";
}

TEST(HostileOutput, AFailedRunKeepsThePreviousFileIntact) {
  TempDir dir;
  const fs::path target = dir.write("out.csv", "previous result\n");
  try {
    AtomicFile f(target);
    f.stream() << "new, partial";
    throw InputError("in.csv", 3, 1, "bad row");
  } catch (const InputError&) {
  }
  std::ifstream in(target);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "previous result");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 1);
}

TEST(HostileOutput, AnUnwritableTargetIsAnInputErrorAndLeavesNoTemporary) {
  TempDir dir;
  const fs::path target = dir.path() / "a_directory";
  fs::create_directories(target);
  expect_input_error(
      [&] {
        AtomicFile f(target);
        f.stream() << "table";
        f.commit();  // cannot rename a file over a directory
      },
      target.string(), 0, "cannot rename into place", "directory as output");
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 1)
      << "a temporary file was left behind";
}
