// Dataset files: parsing, class order, and located errors.
#include "io/error.hpp"
#include "learn/dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <fstream>
#include <sstream>

using namespace sharc;
using namespace sharc::learn;

namespace {
// Runs `f` expecting an InputError at line:column, returns its message.
template <typename F>
std::string expect_error_at(F&& f, long line, long column) {
  try {
    f();
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}
}  // namespace

TEST(LearnDataset, ParsesGeneratorLayoutInCanonicalClassOrder) {
  const std::string text =
      "force_norm,angle,distance,label,user,t\n"
      "12.5,0.1,0.01,coinciding,3,0.00\n"
      "0.5,1.5707963,0.002,accompany,3,0.01\n"
      "30,3.1415926536,0.0,opposite,4,1.5\n";
  const Dataset d = parse_dataset(text, "mem.csv");
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d.class_names, (std::vector<std::string>{"accompany", "opposite", "coinciding"}));
  EXPECT_EQ(d.y, (std::vector<int>{2, 0, 1}));
  EXPECT_EQ(d.user, (std::vector<int>{3, 3, 4}));
  EXPECT_DOUBLE_EQ(d.t[2], 1.5);
  EXPECT_DOUBLE_EQ(d.x(0, 0), 12.5);
  EXPECT_DOUBLE_EQ(d.x(0, 1), 0.1);
  EXPECT_DOUBLE_EQ(d.x(0, 2), 0.01);
  EXPECT_LE(d.x(2, 1), std::numbers::pi);
  EXPECT_EQ(d.line, (std::vector<long>{2, 3, 4}));
  EXPECT_EQ(d.class_counts(), (std::vector<std::size_t>{1, 1, 1}));
}

TEST(LearnDataset, LabRecordingLayoutAndUnknownLabelsAfterKnownOnes) {
  const std::string text =
      "force_norm,angle,distance,label\n"
      "1,0.1,0.01,opposite_deviation\n"
      "1,0.1,0.01,zigzag\n"
      "1,0.1,0.01,coinciding\n";
  const Dataset d = parse_dataset(text, "lab.csv");
  EXPECT_FALSE(d.has_user());
  EXPECT_FALSE(d.has_time());
  EXPECT_EQ(d.class_names, (std::vector<std::string>{"coinciding", "opposite_deviation", "zigzag"}));
}

TEST(LearnDataset, ValueErrorsAreLocated) {
  const std::string head = "force_norm,angle,distance,label\n1,0.5,0.01,coinciding\n";
  expect_error_at([&] { (void)parse_dataset(head + "-1,0.5,0.01,opposite\n", "f.csv"); }, 3, 1);
  expect_error_at([&] { (void)parse_dataset(head + "1,  3.5,0.01,opposite\n", "f.csv"); }, 3, 5);
  expect_error_at([&] { (void)parse_dataset(head + "1,0.5,-0.01,opposite\n", "f.csv"); }, 3, 7);
  expect_error_at([&] { (void)parse_dataset(head + "1,abc,0.01,opposite\n", "f.csv"); }, 3, 3);
  expect_error_at([&] { (void)parse_dataset(head + "1,0.5,0.01\n", "f.csv"); }, 3, 1);
  const std::string msg = expect_error_at(
      [&] { (void)parse_dataset("force_norm,angle,distance,label,user\n1,0.5,0.01,opposite,2.5\n", "u.csv"); }, 2, 21);
  EXPECT_NE(msg.find("u.csv:2:21"), std::string::npos) << msg;
  expect_error_at([&] { (void)parse_dataset("force_norm,angle,label\n1,0.5,opposite\n", "m.csv"); }, 1, 1);
}

TEST(LearnDataset, LabelsMustBeClassesOfTheModel) {
  const std::vector<std::string> classes{"accompany", "opposite"};
  const std::string text = "force_norm,angle,distance,label\n1,0.5,0.01,opposite\n2,0.5,0.01,coinciding\n";
  const std::string msg = expect_error_at([&] { (void)parse_dataset(text, "e.csv", &classes); }, 3, 12);
  EXPECT_NE(msg.find("coinciding"), std::string::npos);
  const Dataset ok = parse_dataset("force_norm,angle,distance,label\n1,0.5,0.01,opposite\n", "e.csv", &classes);
  EXPECT_EQ(ok.y, std::vector<int>{1});
  EXPECT_EQ(ok.class_names, classes);
}

TEST(LearnDataset, TooManyClassesIsLocated) {
  std::string text = "force_norm,angle,distance,label\n";
  for (int i = 0; i < 9; ++i) text += "1,0.5,0.01,c" + std::to_string(i) + "\n";
  expect_error_at([&] { (void)parse_dataset(text, "many.csv"); }, 10, 12);
}

TEST(LearnDataset, WriteReadRoundTripAndConcatenate) {
  std::ostringstream out;
  out << kDatasetHeader << "\n";
  write_dataset_row(out, Features{.force_norm = 12.25, .angle = 0.5, .distance = 0.0125}, "coinciding", 7, 1.25);
  write_dataset_row(out, Features{.force_norm = 0.0, .angle = kUndefinedAngle, .distance = 0.0}, "accompany", 7, 1.26);
  const Dataset a = parse_dataset(out.str(), "a.csv");
  EXPECT_DOUBLE_EQ(a.x(0, 0), 12.25);
  EXPECT_DOUBLE_EQ(a.x(0, 1), 0.5);
  EXPECT_DOUBLE_EQ(a.x(0, 2), 0.0125);
  EXPECT_NEAR(a.x(1, 1), kUndefinedAngle, 1e-8);
  EXPECT_EQ(a.user[1], 7);
  EXPECT_DOUBLE_EQ(a.t[1], 1.26);

  const Dataset b = parse_dataset("force_norm,angle,distance,label\n1,3,0,opposite\n", "b.csv");
  const Dataset c = concatenate({a, b});
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(c.class_names, (std::vector<std::string>{"accompany", "opposite", "coinciding"}));
  EXPECT_EQ(c.y, (std::vector<int>{2, 0, 1}));
  EXPECT_FALSE(c.has_user());  // b has none

  const Dataset s = subset(c, {2, 0});
  EXPECT_EQ(s.y, (std::vector<int>{1, 2}));
  EXPECT_DOUBLE_EQ(s.x(1, 0), 12.25);
}

TEST(LearnDataset, MissingFileIsAnInputError) {
  EXPECT_THROW((void)read_dataset("/nonexistent/x.csv"), io::InputError);
}

TEST(DatasetArrays, MakeDatasetChecksRowsAsTheFileReaderDoes) {
  Eigen::MatrixXd x(3, 3);
  x << 1.0, 0.5, 0.1, 2.0, 3.0, 0.0, 0.0, 1.5, 0.2;
  const std::vector<std::string> labels{"opposite", "wave", "accompany"};
  const sharc::learn::Dataset d = sharc::learn::make_dataset(x, labels, {0, 0, 1}, {0.0, 0.01, 0.0});
  // The known classes first, in the canonical order, then the others as they appear.
  EXPECT_EQ(d.class_names, (std::vector<std::string>{"accompany", "opposite", "wave"}));
  EXPECT_EQ(d.y, (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(d.user, (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(sharc::learn::class_names_of(labels), d.class_names);
  Eigen::MatrixXd bad = x;
  bad(1, 1) = 4.0;
  try {
    (void)sharc::learn::make_dataset(bad, labels);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "row 1: angle must be in [0, pi] [rad]");  // parse_dataset's message
  }
  bad = x;
  bad(2, 0) = -1.0;
  EXPECT_THROW((void)sharc::learn::make_dataset(bad, labels), std::invalid_argument);
  EXPECT_THROW((void)sharc::learn::make_dataset(x, labels, {0.0, 0.5, 1.0}), std::invalid_argument);  // user id
  const std::vector<std::string> model_classes{"accompany", "opposite"};
  try {
    (void)sharc::learn::make_dataset(x, labels, {}, {}, &model_classes);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "row 1: label 'wave' is not a class of the model (accompany, opposite)");
  }
  EXPECT_THROW((void)sharc::learn::make_dataset(x.leftCols(2), labels), std::invalid_argument);
}
