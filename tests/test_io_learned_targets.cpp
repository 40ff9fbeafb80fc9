// The learned places as a file: the `targets:` block saves and loads back unchanged, and is a valid
// --config; a bad one is refused at the offending key.
#include "io/config_json.hpp"
#include "io/config_yaml.hpp"
#include "io/error.hpp"
#include "io/learned_targets_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

using namespace sharc;
using namespace sharc::io;

namespace {
std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sharc_learned_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}
}  // namespace

TEST(LearnedTargetsFile, ASavedSetLoadsBackUnchanged) {
  LearnedTargetStore store;
  // Positions that no short decimal holds exactly, visits and idle times of every kind.
  store.record_dwell(Vec3(0.1 / 3.0, -0.7 / 3.0, 0.3));
  store.record_dwell(Vec3(0.1 / 3.0 + 0.004, -0.7 / 3.0, 0.3 + 1e-9));
  store.record_dwell(Vec3(0.55, 0.25, std::nextafter(0.3, 1.0)));
  for (int i = 0; i < 1234; ++i) store.advance(0.001);
  store.record_dwell(Vec3(-0.4, 0.35, 0.2));
  ASSERT_EQ(store.size(), 3u);
  const auto path = scratch("places.yaml");
  save_learned_targets(path, store, TargetSource::Both, "a test\nof two lines");

  const LearnedPlaces loaded = load_learned_targets(path);
  ASSERT_EQ(loaded.size(), store.size());
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    EXPECT_EQ(loaded[i].position, store.places()[i].position) << i;  // bit for bit
    EXPECT_EQ(loaded[i].visits, store.places()[i].visits) << i;
    EXPECT_EQ(loaded[i].idle, store.places()[i].idle) << i;
  }
  LearnedTargetStore again;
  ASSERT_TRUE(again.load(loaded));
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    EXPECT_EQ(again.places()[i].position, store.places()[i].position);
    EXPECT_EQ(again.places()[i].confidence, store.places()[i].confidence);
    EXPECT_EQ(again.places()[i].promoted, store.places()[i].promoted);
  }
  // The same file is a configuration: source and places reach the controller.
  const ControllerConfig c = controller_config(load_yaml(path));
  EXPECT_EQ(c.targets.source, TargetSource::Both);
  EXPECT_EQ(c.targets.learned.size(), 3u);
  // And the effective configuration carries them through JSON as well (the web page's and Python's way).
  const ControllerConfig j = config_from_json(config_to_json(c), "j.json");
  ASSERT_EQ(j.targets.learned.size(), 3u);
  EXPECT_EQ(j.targets.learned[0].position, c.targets.learned[0].position);
  EXPECT_EQ(j.targets.learned[0].visits, c.targets.learned[0].visits);
  std::filesystem::remove_all(path.parent_path());
}

TEST(LearnedTargetsFile, BadPlacesAreRefusedAtTheirKey) {
  const auto expect_error = [](const std::string& yaml, const std::string& fragment) {
    try {
      (void)controller_config(parse_yaml(yaml, "t.yaml"));
      FAIL() << "accepted:\n" << yaml;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("targets:\n  source: taught\n", "'taught' is not one of given, learned, both");
  expect_error("targets:\n  learned:\n    - {position: [0.1, 0.2], visits: 2}\n", "targets.learned[0].position");
  expect_error("targets:\n  learned:\n    - {position: [0.1, 0.2, 0.3], visits: 0}\n", "visits: must be >= 1");
  expect_error("targets:\n  learned:\n    - {position: [0.1, 0.2, 0.3], idle: -1}\n", "idle: must be >= 0");
  expect_error("targets:\n  learned:\n    - {position: [0.1, 0.2, 0.3], count: 2}\n", "count");
  expect_error("targets:\n  learned:\n    - {visits: 2}\n", "position: is missing");
  expect_error("targets:\n  learned:\n    - {position: [0.1, 0.2, 3000]}\n", "targets.learned[0].position[2]");
  std::string many = "targets:\n  learned:\n";
  for (int i = 0; i < 33; ++i) many += "    - {position: [0.1, 0.2, 0.3]}\n";
  expect_error(many, "at most 32");
}

TEST(LearnedTargetsFile, SharcTargetsFindsTheStopsOfAPoseStream) {
  // A pose-only stream at 50 Hz (no t column: --dt): the hand goes home -> A -> B -> A -> B -> home,
  // 0.5 s still at each, moving at 0.2 m/s in between; a 0.06 s pause half-way is too short to count,
  // and a 0.5 s pause half-way from home to A is passed through (straight on: no visit).
  const Vec3 home(0.5, 0.0, 0.45), a(0.45, 0.4, 0.25), b(0.45, -0.4, 0.25);
  const std::vector<Vec3> route{home, a, b, a, b, home};
  const double dt = 0.02;
  std::string csv = "x,y,z,q1,q2,q3,q4\n";
  const auto row = [&](const Vec3& p) {
    csv += std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z()) + ",0,0,0,1\n";
  };
  for (std::size_t leg = 0; leg < route.size(); ++leg) {
    for (int i = 0; i < 25; ++i) row(route[leg]);
    if (leg + 1 == route.size()) break;
    const Vec3 d = route[leg + 1] - route[leg];
    const int steps = static_cast<int>(d.norm() / (0.2 * dt));
    for (int i = 1; i <= steps; ++i) {
      row(route[leg] + d * (static_cast<double>(i) / steps));
      if (i == steps / 2)
        for (int k = 0; k < (leg == 0 ? 25 : 3); ++k) row(route[leg] + d * (static_cast<double>(i) / steps));
    }
  }
  const auto input = scratch("stream.csv");
  const auto out = scratch("targets.yaml");
  { std::ofstream(input) << csv; }
  const std::string sharc = std::string(SHARC_BIN_DIR) + "/sharc";
  ASSERT_EQ(std::system((sharc + " targets --input " + input.string() + " --dt 0.02 --out " + out.string() +
                         " > /dev/null").c_str()), 0);
  const ControllerConfig c = controller_config(load_yaml(out));
  EXPECT_EQ(c.targets.source, TargetSource::Learned);
  ASSERT_EQ(c.targets.learned.size(), 3u) << "home, A and B; neither pause is a visit";
  // Home is left once: the stream ends standing there, a stop not left yet.
  const std::array<std::pair<Vec3, unsigned>, 3> expected{{{home, 1u}, {a, 2u}, {b, 2u}}};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT((c.targets.learned[i].position - expected[i].first).norm(), 1e-3) << i;
    EXPECT_EQ(c.targets.learned[i].visits, expected[i].second) << i;
  }
  // Bad input: a clear error and exit code 2, no output file.
  std::filesystem::remove(out);
  EXPECT_EQ(WEXITSTATUS(std::system((sharc + " targets --input " + input.string() + " --out " + out.string() +
                                     " 2> /dev/null").c_str())), 2) << "no t column and no --dt";
  EXPECT_FALSE(std::filesystem::exists(out));
  { std::ofstream(input) << "x,y\n0.1,0.2\n"; }
  EXPECT_EQ(WEXITSTATUS(std::system((sharc + " targets --input " + input.string() + " --dt 0.02 --out " +
                                     out.string() + " 2> /dev/null").c_str())), 2) << "no z column";
  std::filesystem::remove_all(input.parent_path());
}
