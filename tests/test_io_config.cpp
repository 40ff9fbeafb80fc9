#include "io/config_yaml.hpp"
#include "io/error.hpp"

#include <gtest/gtest.h>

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
  EXPECT_EQ(c.intention.class_behaviours.size(), 5u);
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
  EXPECT_NO_THROW((void)controller_config(parse_yaml("sim:\n  anything: 1\nros:\n  rate: 100\n", "c.yaml")));
}
