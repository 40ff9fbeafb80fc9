// The rich inputs offline (learn/stream.hpp): computed from a dataset's motion columns by the
// controller's own code, they are what the controller fed its model online, cycle for cycle; the motion
// columns are all or none; a rich model needs them, and is trained and named as such.
#include "../tests/closed_loop.hpp"
#include "io/error.hpp"
#include "learn/dataset.hpp"
#include "learn/stream.hpp"
#include "learn/trainer.hpp"

#include <sharc/mlp.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

using namespace sharc;
using namespace sharc::learn;

namespace {

// Two classes, one linear layer reading every rich input with its own weight, so any input that
// differs between online and offline changes the posteriors; without `read_memory` the direction
// memory's two inputs are not read.
MlpModel dense_rich_model(bool read_memory = true) {
  MlpModel m;
  DenseLayer l;
  l.weights = Eigen::MatrixXd::Zero(2, static_cast<Eigen::Index>(kNumRichInputs));
  const double w[kNumRichInputs] = {0.05, -0.4, 8.0, 0.7, -0.3, 0.004, -0.006, 6.0, -5.0, 0.5};
  for (std::size_t k = 0; k < kNumRichInputs; ++k) {
    l.weights(0, static_cast<Eigen::Index>(k)) = w[k];
    l.weights(1, static_cast<Eigen::Index>(k)) = -w[k];
  }
  if (!read_memory) l.weights.middleCols(static_cast<Eigen::Index>(kNumFeatures), 2).setZero();
  l.bias = Eigen::VectorXd::Zero(2);
  l.activation = Activation::Linear;
  m.layers = {l};
  m.input_mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(kNumRichInputs));
  m.input_std = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(kNumRichInputs));
  m.class_names = {"opposite", "coinciding"};
  m.feature_names.assign(kRichInputNames.begin(), kRichInputNames.end());
  m.memory = DirectionMemoryConfig{2.0, 0.2};
  return m;
}

}  // namespace

namespace {
// A closed loop with `model` and one selected target: 3 s at 1 kHz under push(t). Every cycle is
// written as a dataset row (features, the force acted on, the command the controller had, the path),
// except, with `drop_zero_force`, the zero-force cycles after the first 50 ms (as a recording drops
// them); `online` gets the controller's posterior of the second class for each row written.
struct RecordedLoop {
  std::string csv;
  std::vector<double> online;
  int dropped = 0;
};
void record_rich_loop(const MlpModel& model, const std::function<Vec3(double)>& push, bool drop_zero_force,
                      RecordedLoop& r) {
  ControllerConfig cfg = test::test_config();
  cfg.intention.posterior_time_constant = 0.0;  // the posteriors are the raw ones
  cfg.intention.no_contact_time = 0.0;
  cfg.targets.candidates = {Vec3(0.6, 0.2, 0.0)};
  cfg.targets.predict = false;
  cfg.shared.restart_on_opposite = false;
  Controller c(cfg, model);
  Input in;
  Output out;
  c.update(in, out);  // at rest, nothing pushed
  in.pose_measured = out.pose_command;
  c.select_target(0);
  const Vec3 path_direction = cfg.targets.candidates[0] - out.pose_command.position;
  std::ostringstream csv;
  csv << dataset_header(true) << "\n";
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 0.001;
    in.wrench_sensor.force = push(t);
    const Vec3 velocity_before = out.twist_command.linear;
    c.update(in, out);
    in.pose_measured = out.pose_command;
    ASSERT_EQ(out.status, Status::Ok);
    ASSERT_EQ(out.selected_target, 0) << i;
    if (drop_zero_force && t >= 0.05 && out.force_base.squaredNorm() == 0.0) {
      ++r.dropped;
      continue;
    }
    write_dataset_row(csv, out.features, "coinciding", 0, t, out.force_base, velocity_before, path_direction);
    r.online.push_back(out.posteriors[1]);
  }
  r.csv = csv.str();
}

// The largest difference between the posteriors of the offline inputs `x` and the controller's.
double worst_offline_difference(const MlpModel& model, const Eigen::MatrixXd& x, const std::vector<double>& online) {
  const MlpClassifier classifier(model);
  MlpWorkspace ws = classifier.workspace();
  double worst = 0.0;
  double p[2];
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const Eigen::VectorXd row = x.row(i).transpose();
    classifier.classify(row.data(), p, ws);
    worst = std::max(worst, std::abs(p[1] - online[static_cast<std::size_t>(i)]));
  }
  return worst;
}
}  // namespace

TEST(LearnRich, OfflineInputsAreWhatTheControllerFedItsModel) {
  // Every cycle of a closed loop as a row: the offline inputs of those rows through the same classifier
  // must give the controller's posteriors row for row.
  const MlpModel model = dense_rich_model();
  // At rest for the first 50 ms (the online history started a cycle earlier, at rest too), then a push
  // along the path, one turning against it, and a let-go.
  const auto push = [](double t) {
    return t < 0.05 ? Vec3::Zero()
         : t < 1.0  ? Vec3(14.0, 4.0 * std::sin(5.0 * t), 1.0)
         : t < 2.0  ? Vec3(14.0 - 30.0 * (t - 1.0), 6.0, 0.0)
                    : Vec3(0.2, 0.0, 0.0);
  };
  RecordedLoop loop;
  ASSERT_NO_FATAL_FAILURE(record_rich_loop(model, push, false, loop));
  const Dataset d = parse_dataset(loop.csv, "loop.csv", &model.class_names);
  ASSERT_TRUE(d.has_motion());
  const Eigen::MatrixXd x = model_inputs(d, InputLayout::Rich, model.memory, StreamOptions{});
  ASSERT_EQ(x.cols(), static_cast<Eigen::Index>(kNumRichInputs));
  // The rows carry 9 significant digits: the posteriors agree to about that.
  EXPECT_LT(worst_offline_difference(model, x, loop.online), 1e-6);
  // The inputs moved: the test saw the force rate and the velocity, not constants.
  EXPECT_GT(x.col(5).cwiseAbs().maxCoeff(), 10.0);     // force_rate_along [N/s]
  EXPECT_GT(x.col(7).maxCoeff(), 0.01);                // velocity_along [m/s]
  EXPECT_EQ(x.col(9).maxCoeff(), kRichPushAgeCap);     // push_age: before the push, and after the let-go
}

TEST(LearnRich, OfflineInputsFillTheZeroForceCyclesTheRowsDropped) {
  // The same closed loop with two let-goes, and the rows of the zero-force cycles dropped after the
  // stream's start, as a recording drops them (zero_force) and the generator writes only touching rows.
  // Online the force history ran through those cycles with zero force; offline it must fill the missing
  // time likewise, across a let-go longer than max_gap (0.3 s) as across a short one (30 ms). The
  // direction memory restarts offline at a gap longer than max_gap, so the model here does not read it.
  const MlpModel model = dense_rich_model(false);
  const auto push = [](double t) {
    return t < 0.05   ? Vec3::Zero()
         : t < 0.8  ? Vec3(14.0, 4.0 * std::sin(5.0 * t), 1.0)
         : t < 1.1  ? Vec3::Zero()
         : t < 1.6  ? Vec3(10.0, -6.0, 0.5)
         : t < 1.63 ? Vec3::Zero()
         : t < 2.5  ? Vec3(14.0 - 30.0 * (t - 1.63), 6.0, 0.0)
                    : Vec3(1.0, 0.0, 0.0);
  };
  RecordedLoop loop;
  ASSERT_NO_FATAL_FAILURE(record_rich_loop(model, push, true, loop));
  // Both let-goes were dropped, nothing else (1 ms cycles; the wrench low-pass takes a few of them to
  // fall into the deadband).
  EXPECT_GT(loop.dropped, 250);
  EXPECT_LE(loop.dropped, 330);
  const Dataset d = parse_dataset(loop.csv, "loop.csv", &model.class_names);
  const Eigen::MatrixXd x = model_inputs(d, InputLayout::Rich, model.memory, StreamOptions{});
  ASSERT_EQ(static_cast<std::size_t>(x.rows()), loop.online.size());
  EXPECT_LT(worst_offline_difference(model, x, loop.online), 1e-6);
  // The re-grasp's first row reads the rise from zero force as a rate (a restarted history reads 0).
  std::size_t regrasp = 0;
  while (d.t[regrasp] < 1.0) ++regrasp;
  EXPECT_GT(d.t[regrasp], 1.1 - 1e-9);
  const auto r = static_cast<Eigen::Index>(regrasp);
  EXPECT_GT(std::hypot(x(r, 5), x(r, 6)), 10.0) << x(r, 5) << " " << x(r, 6);
}

TEST(LearnRich, MotionColumnsAreAllOrNone) {
  const std::string full = dataset_header(true) + "\n1,0.5,0.01,coinciding,0,0.0,1,0,0,0.1,0,0,1,0,0\n";
  const Dataset d = parse_dataset(full, "m.csv");
  ASSERT_TRUE(d.has_motion());
  EXPECT_EQ(d.motion(0, 0), 1.0);
  EXPECT_EQ(d.motion(0, 3), 0.1);
  EXPECT_EQ(d.motion(0, 6), 1.0);
  try {
    (void)parse_dataset("force_norm,angle,distance,label,force_base_x\n1,0.5,0.01,coinciding,1\n", "p.csv");
    FAIL() << "a partial set of motion columns was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("force_base_y"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("p.csv"), std::string::npos) << e.what();
  }
  // Subsets and concatenations keep them; without them the rich inputs are refused by file name.
  EXPECT_TRUE(subset(d, {0, 0}).has_motion());
  EXPECT_TRUE(concatenate({d, d}).has_motion());
  const Dataset bare = parse_dataset("force_norm,angle,distance,label,t\n1,0.5,0.01,coinciding,0\n", "bare.csv");
  EXPECT_FALSE(concatenate({d, bare}).has_motion());
  try {
    (void)model_inputs(bare, InputLayout::Rich, DirectionMemoryConfig{}, StreamOptions{});
    FAIL() << "rich inputs without motion columns";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bare.csv"), std::string::npos) << e.what();
  }
}

TEST(LearnRich, TrainerNamesTheRichInputs) {
  // Two classes that only the commanded velocity along the path tells apart (same force and angle).
  std::ostringstream csv;
  csv << dataset_header(true) << "\n";
  for (int i = 0; i < 400; ++i) {
    const bool forward = (i / 50) % 2 == 0;
    write_dataset_row(csv, Features{.force_norm = 5.0, .angle = 1.2, .distance = 0.01}, forward ? "coinciding" : "opposite",
                      0, 0.01 * i, Vec3(3.0, 4.0, 0.0), Vec3(forward ? 0.1 : -0.1, 0.0, 0.0), Vec3(1.0, 0.0, 0.0));
  }
  const Dataset d = parse_dataset(csv.str(), "v.csv");
  TrainOptions o;
  apply_arch(Arch::Memory, o);
  o.rich_inputs = true;
  o.validation_fraction = 0.0;
  o.max_epochs = 60;
  const TrainResult r = train_mlp(d, o);
  EXPECT_EQ(r.model.feature_names, std::vector<std::string>(kRichInputNames.begin(), kRichInputNames.end()));
  EXPECT_EQ(r.model.num_inputs(), kNumRichInputs);
  EXPECT_GT(r.train_accuracy, 0.97);
  // The memory recogniser on the paper's features cannot tell them apart.
  o.rich_inputs = false;
  EXPECT_LT(train_mlp(d, o).train_accuracy, 0.75);
}
