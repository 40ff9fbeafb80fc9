#include "io/config_yaml.hpp"
#include "io/error.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

using namespace sharc;
using namespace sharc::io;

namespace {
void expect_error(const std::string& yaml, long line, const std::string& fragment) {
  try {
    (void)controller_config(parse_yaml(yaml, "c.yaml"));
    FAIL() << "expected an error for:\n" << yaml;
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Config, BundledDefaultLoadsAndMatchesTheDocumentedValues) {
  const ControllerConfig c = controller_config(load_yaml(SHARC_SOURCE_DIR "/config/default.yaml"));
  EXPECT_EQ(c.period, 0.001);
  EXPECT_EQ(c.admittance.mass, Vec3(10, 10, 10));
  EXPECT_EQ(c.admittance.damping, Vec3(255, 255, 255));
  EXPECT_EQ(c.safety.max_velocity, 0.25);
  EXPECT_EQ(c.safety.force_limit, 140.0);
  EXPECT_EQ(c.targets.candidates.size(), 4u);
  EXPECT_EQ(c.intention.behaviours.size(), 5u);
}

TEST(Config, EmptyDocumentGivesTheCoreDefaults) {
  const ControllerConfig c = controller_config(parse_yaml("", "c.yaml"));
  EXPECT_EQ(c.motion.omega, ControllerConfig{}.motion.omega);
}

TEST(Config, ErrorsPointAtTheOffendingKey) {
  expect_error("admittance:\n  mass: [10, -1, 10]\n", 2, "admittance.mass[1]");
  expect_error("admittance:\n  mas: [10, 10, 10]\n", 2, "unknown key");
  expect_error("motion:\n  omega: fast\n", 2, "'fast' is not a number");
  expect_error("motion:\n  omega: [1, 2]\n", 2, "expected a number");
  expect_error("safety:\n  max_velocity: .nan\n", 2, "must be finite");
  expect_error("wobble: 1\n", 1, "unknown section");
  expect_error("motion: {omega: 2\n", 2, "YAML syntax");
  expect_error("intention:\n  behaviours:\n    coinciding: sideways\n", 3, "'sideways' is not one of");
  expect_error("targets:\n  candidates: [[0, 0], [1, 1, 1]]\n", 2, "targets.candidates[0]");
  expect_error("- 1\n- 2\n", 1, "mapping of sections");
}

TEST(Config, OtherLayersSectionsAreLeftToThem) {
  EXPECT_NO_THROW((void)controller_config(parse_yaml("case_study:\n  users: 1\nros:\n  rate: 100\noperator: {}\n", "c.yaml")));
}

namespace {
// Every top-level key of config/default.yaml, each as a document of its own, with the shipped value.
std::vector<std::string> single_key_documents() {
  const YAML::Node shipped = YAML::LoadFile(SHARC_SOURCE_DIR "/config/default.yaml");
  std::vector<std::string> docs;
  for (const auto& section : shipped) {
    const std::string name = section.first.Scalar();
    if (name == "case_study") continue;  // not the core's
    if (!section.second.IsMap()) {
      YAML::Emitter e;
      e << YAML::BeginMap << YAML::Key << name << YAML::Value << section.second << YAML::EndMap;
      docs.emplace_back(e.c_str());
      continue;
    }
    for (const auto& key : section.second) {
      YAML::Emitter e;
      e << YAML::BeginMap << YAML::Key << name << YAML::Value << YAML::BeginMap << YAML::Key << key.first
        << YAML::Value << key.second << YAML::EndMap << YAML::EndMap;
      docs.emplace_back(e.c_str());
    }
  }
  return docs;
}
std::string dump(const ControllerConfig& c) {
  std::ostringstream out;
  dump_yaml(out, c, false);
  return out.str();
}
}  // namespace

TEST(Config, AnyOneKeyAloneGivesExactlyTheShippedConfiguration) {
  // The safety defect this guards against: a partial file silently losing the taring, the filter and
  // the workspace box it documents. default.yaml, the C++ defaults and a file of one key must agree.
  const std::string shipped = dump(controller_config(load_yaml(SHARC_SOURCE_DIR "/config/default.yaml")));
  EXPECT_EQ(dump(ControllerConfig{}), shipped);
  EXPECT_EQ(dump(controller_config(parse_yaml("", "empty.yaml"))), shipped);
  const auto docs = single_key_documents();
  EXPECT_GT(docs.size(), 40u);
  for (const std::string& doc : docs) EXPECT_EQ(dump(controller_config(parse_yaml(doc, "one.yaml"))), shipped) << doc;
  // And a changed key changes exactly that key.
  ControllerConfig expected;
  expected.wrench.force_deadband = 2.5;
  EXPECT_EQ(dump(controller_config(parse_yaml("wrench:\n  force_deadband: 2.5\n", "one.yaml"))), dump(expected));
}

TEST(Config, UnknownSectionsAndKeysListTheValidNames) {
  expect_error("wobble: 1\n", 1, "wobble: unknown section (expected one of: period, wrench, admittance, motion, "
                                 "intention, targets, target_learning, shared, tank, safety, operator, case_study, interface, ros)");
  expect_error("motion:\n  omga: 1\n", 2, "motion.omga: unknown key (expected one of: omega, zeta, max_velocity, max_acceleration)");
}
