// Checks against the lab's real recordings (../shared/data/prisma-iiwa). They are not part of the
// project: every test here skips when the folder is absent (a user's fresh machine).
#include "io/csv.hpp"
#include "sim/dataset.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

using namespace sharc;
using namespace sharc::sim;

namespace {
std::filesystem::path real_data_dir() {
  if (const char* env = std::getenv("SHARC_PRISMA_DATA")) return env;
  return std::filesystem::path(SHARC_SOURCE_DIR) / ".." / "shared" / "data" / "prisma-iiwa";
}
}  // namespace

TEST(SimOperatorRealData, PassiveSessionStatisticsAreTheOnesCalibratedTo) {
  const auto file = real_data_dir() / "passive_force.csv";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
  io::CsvSchema schema;
  schema.required = {"fx", "fy", "fz", "force_norm"};
  const auto table = io::read_csv(file, schema);
  std::vector<double> f;
  for (const auto& r : table.rows) f.push_back(r[3]);
  const ForceStats real = force_stats(f);
  // The figures the calibration targets (README and docs/LEARNING.md).
  EXPECT_NEAR(real.mean, 19.1, 0.05);
  EXPECT_NEAR(real.std, 16.0, 0.05);
  EXPECT_NEAR(real.max, 83.3, 0.05);
  EXPECT_NEAR(real.nonzero_mean, 24.0, 0.05);
  EXPECT_NEAR(real.zero_fraction, 0.204, 0.005);
}
