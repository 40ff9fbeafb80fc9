// The `operator:` section: the simulated users' population as the configuration document sets it.
#include "sim/population_config.hpp"

#include "io/config_yaml.hpp"
#include "io/error.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using namespace sharc;

TEST(PopulationConfig, AbsentSectionIsTheDocumentedPopulation) {
  const sim::UserPopulation p = sim::population_config(io::parse_yaml("period: 0.001\n", "t.yaml"));
  const sim::UserPopulation documented;
  EXPECT_DOUBLE_EQ(p.median.reach_speed, documented.median.reach_speed);
  EXPECT_DOUBLE_EQ(p.spread.push_force, documented.spread.push_force);
}

TEST(PopulationConfig, KeysGivenReplaceOnlyThemselves) {
  const sim::UserPopulation p = sim::population_config(
      io::parse_yaml("operator:\n  median: {reach_speed: 0.2}\n  spread: {push_force: 0}\n", "t.yaml"));
  const sim::UserPopulation documented;
  EXPECT_DOUBLE_EQ(p.median.reach_speed, 0.2);
  EXPECT_DOUBLE_EQ(p.spread.push_force, 0.0);
  EXPECT_DOUBLE_EQ(p.median.hand_stiffness, documented.median.hand_stiffness);
  EXPECT_DOUBLE_EQ(p.spread.reach_speed, documented.spread.reach_speed);
}

TEST(PopulationConfig, ErrorsNameTheKeyAndListTheValidOnes) {
  try {
    (void)sim::population_config(io::parse_yaml("operator:\n  median:\n    reach_sped: 0.2\n", "t.yaml"));
    FAIL() << "unknown key accepted";
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(what.find("operator.median.reach_sped: unknown operator parameter"), std::string::npos) << what;
    EXPECT_NE(what.find("reach_speed"), std::string::npos) << what;
    EXPECT_NE(what.find("opposite_aim_factor"), std::string::npos) << what;
  }
  EXPECT_THROW((void)sim::population_config(io::parse_yaml("operator:\n  spread: {push_force: -1}\n", "t.yaml")),
               io::InputError);
  EXPECT_THROW((void)sim::population_config(io::parse_yaml("operator:\n  medians: {}\n", "t.yaml")), io::InputError);
  EXPECT_THROW((void)sim::population_config(io::parse_yaml("operator:\n  median: 3\n", "t.yaml")), io::InputError);
}

}  // namespace
