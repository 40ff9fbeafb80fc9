// The shipped model (models/default.json) and the learning pipeline on the lab's real recordings.
#include "io/model_json.hpp"
#include "learn/dataset.hpp"
#include "learn/folds.hpp"
#include "learn/metrics.hpp"
#include "learn/trainer.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <numbers>

using namespace sharc;
using namespace sharc::learn;

namespace {
std::filesystem::path real_data_dir() {
  if (const char* env = std::getenv("SHARC_PRISMA_DATA")) return env;
  return std::filesystem::path(SHARC_SOURCE_DIR) / ".." / "shared" / "data" / "prisma-iiwa";
}
int classify(const MlpModel& m, double force, double angle, double distance) {
  Eigen::MatrixXd x(1, 3);
  x << force, angle, distance;
  return predict(m, x)[0];
}
}  // namespace

TEST(LearnDefaultModel, IsThePapersNetworkAndSeparatesPrototypes) {
  const auto file = io::load_model(std::filesystem::path(SHARC_SOURCE_DIR) / "models" / "default.json");
  const MlpModel& m = file.model;
  ASSERT_EQ(m.class_names, (std::vector<std::string>{"accompany", "opposite", "coinciding", "coinciding_deviation"}));
  ASSERT_EQ(m.layers.size(), 2u);
  EXPECT_EQ(m.layers[0].weights.rows(), 25);  // 3-25-4 (Sec. 4)
  EXPECT_EQ(file.provenance["seed"], 1);
  EXPECT_NE(file.provenance["command"].get<std::string>().find("sharc train"), std::string::npos);
  // One prototype per Table 1 class, in the units of the features.
  EXPECT_EQ(classify(m, 0.0, std::numbers::pi / 2, 0.002), 0) << "no force: accompany";
  EXPECT_EQ(classify(m, 0.8, 1.2, 0.002), 0) << "a light touch: accompany";
  EXPECT_EQ(classify(m, 20.0, 3.05, 0.005), 1) << "pushing against the plan: opposite";
  EXPECT_EQ(classify(m, 20.0, 3.05, 0.15), 1) << "pushed back past the start of the path: still opposite";
  EXPECT_EQ(classify(m, 12.0, 0.1, 0.003), 2) << "pushing along the plan: coinciding";
  EXPECT_EQ(classify(m, 12.0, 1.4, 0.04), 3) << "pushing sideways off the path: coinciding deviation";
}

TEST(LearnRealData, LabRecordingsParseAndBlockedCrossValidationLearnsSomething) {
  const auto file = real_data_dir() / "intention_train.csv";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
  const Dataset d = read_dataset(file);
  ASSERT_EQ(d.size(), 8732u);
  EXPECT_EQ(d.class_names,
            (std::vector<std::string>{"opposite", "coinciding", "coinciding_deviation", "opposite_deviation"}));
  // 3 folds by class blocks, few epochs: far above the 25-35 % of guessing, below the authors' 79 %.
  const Folds folds = class_block_folds(d.y, d.class_names.size(), 3);
  Confusion pooled(d.class_names);
  for (std::size_t j = 0; j < folds.size(); ++j) {
    const Split s = fold_split(folds, j);
    TrainOptions o;
    o.max_epochs = 25;
    const Dataset test = subset(d, s.test);
    pooled.add(confusion_of(test, predict(train_mlp(subset(d, s.train), o).model, test.x)));
  }
  EXPECT_GT(pooled.accuracy(), 0.6) << pooled.format();
}
