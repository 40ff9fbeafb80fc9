// The recording format: the writer's steps read back exactly, a crash mid-step leaves the completed
// steps and not the partial one, the loop side is allocation-free, bad files are refused by name.
#include "io/error.hpp"
#include "io/protocol.hpp"
#include "io/recording.hpp"
#include "io/recording_writer.hpp"
#include "io/spsc_queue.hpp"
#include "learn/dataset.hpp"

#include "alloc_counter.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace sharc;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sharc_rec_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

io::RecordingInfo info() {
  io::RecordingInfo i;
  i.labels = {"accompany", "opposite", "coinciding", "coinciding_deviation"};
  i.rate_hz = 100.0;
  i.protocol = "test";
  return i;
}

// Cycle `cycle` of step `step`: every value derived from the cycle, so a read-back can be checked.
io::RecordingRow row(std::uint64_t cycle, int step, int label) {
  io::CycleRecord c;
  c.t = 0.01 * static_cast<double>(cycle);
  c.cycle = cycle;
  c.step = step;
  c.label = label;
  c.mode = Mode::Guiding;
  c.behaviour = Behaviour::Opposite;
  c.status = Status::Ok;
  const double k = static_cast<double>(cycle);
  c.wrench_sensor = Wrench{Vec3(k, -k, 0.5), Vec3(0.1, 0.2, 0.3)};
  // Every fourth cycle the operator's force is zero (inside the deadband).
  c.wrench_base = cycle % 4 == 0 ? Wrench{} : Wrench{Vec3(1.0 + k * 1e-3, 2.0, 3.0), Vec3::Zero()};
  c.pose_measured_base.position = Vec3(0.5, 0.1 * k, 0.3);
  c.pose_command_base.position = Vec3(0.5, 0.1 * k + 1e-3, 0.3);
  c.twist_command_base.linear = Vec3(0.01, 0.0, 0.0);
  c.path_start_base = Vec3(0.5, 0.0, 0.3);
  c.path_goal_base = Vec3(0.5, 0.5, 0.3);
  c.features = Features{.force_norm = c.wrench_base.force.norm(), .angle = 0.25 * static_cast<double>(cycle % 12),
                        .distance = 1e-3 * k};
  io::RecordingRow r;
  io::fill_row(c, r);
  return r;
}

}  // namespace

TEST(SpscQueue, DeliversEverythingInOrderAcrossThreads) {
  io::SpscQueue<std::uint64_t> q(64);
  constexpr std::uint64_t n = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < n;)
      if (q.push(i)) ++i;
  });
  std::uint64_t expected = 0, v = 0;
  while (expected < n)
    if (q.pop(v)) {
      ASSERT_EQ(v, expected++);
    }
  producer.join();
  EXPECT_FALSE(q.pop(v));
}

TEST(SpscQueue, RefusesWhenFull) {
  io::SpscQueue<int> q(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(9));
  int v = -1;
  EXPECT_TRUE(q.pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(q.push(9));
}

TEST(Recording, StepsReadBackAsWritten) {
  const fs::path dir = fresh_dir("readback");
  {
    io::RecordingWriter w(dir, info());
    for (std::uint64_t c = 10; c < 60; ++c) ASSERT_TRUE(w.push_row(row(c, 0, 2)));
    w.end_step(0, true, 50, 0);
    for (std::uint64_t c = 60; c < 90; ++c) ASSERT_TRUE(w.push_row(row(c, 1, c < 75 ? 2 : 1)));
    w.end_step(1, true, 30, 0);
    for (std::uint64_t c = 90; c < 95; ++c) ASSERT_TRUE(w.push_row(row(c, 2, 0)));
    w.end_step(2, false, 5, 0);  // stopped: dropped
    ASSERT_TRUE(w.flush(10.0));
    EXPECT_EQ(w.steps_committed(), 2u);
    EXPECT_EQ(w.rows_written(), 85u);
    EXPECT_EQ(w.error(), "");
  }
  EXPECT_FALSE(fs::exists(dir / "step_002.csv"));
  EXPECT_FALSE(fs::exists(dir / "step_002.csv.part"));
  const io::Recording rec = io::read_recording(dir);
  ASSERT_EQ(rec.steps.size(), 2u);
  ASSERT_EQ(rec.listed.size(), 2u);
  EXPECT_EQ(rec.listed[0].rows, 50u);
  EXPECT_EQ(rec.listed[0].cycles, 50u);
  EXPECT_EQ(rec.listed[0].first_cycle, 10u);
  EXPECT_EQ(rec.listed[0].last_cycle, 59u);
  EXPECT_EQ(rec.listed[1].label, "coinciding");
  EXPECT_EQ(rec.info.labels, info().labels);
  EXPECT_DOUBLE_EQ(rec.info.rate_hz, 100.0);
  ASSERT_EQ(rec.steps[1].rows.size(), 30u);
  for (std::size_t s = 0; s < 2; ++s) {
    for (const io::RecordingRow& r : rec.steps[s].rows) {
      const auto cycle = static_cast<std::uint64_t>(r[io::RecordingColumn::cycle]);
      const io::RecordingRow want = row(cycle, static_cast<int>(s), s == 0 || cycle < 75 ? 2 : 1);
      for (std::size_t k = 0; k < io::kNumRecordingColumns; ++k)
        EXPECT_NEAR(r.value[k], want.value[k], 1e-8 * (1.0 + std::abs(want.value[k])))
            << io::recording_columns()[k].name << " at cycle " << cycle;
    }
  }
  fs::remove_all(dir);
}

TEST(Recording, TrainingDataFromARecording) {
  const fs::path dir = fresh_dir("dataset");
  {
    io::RecordingWriter w(dir, info());
    for (std::uint64_t c = 0; c < 40; ++c) w.push_row(row(c, 0, 0));   // accompany: zero-force rows kept
    w.end_step(0, true, 40, 0);
    for (std::uint64_t c = 40; c < 80; ++c) w.push_row(row(c, 1, 1));  // opposite: zero-force rows left out
    w.end_step(1, true, 40, 0);
  }
  const learn::Dataset d = learn::read_dataset(dir);
  ASSERT_EQ(d.size(), 40u + 30u);
  ASSERT_TRUE(d.has_time());
  EXPECT_EQ(d.class_names, (std::vector<std::string>{"accompany", "opposite"}));
  EXPECT_DOUBLE_EQ(d.t[1] - d.t[0], 0.01);  // the row period is the time column's
  for (std::size_t i = 40; i < d.size(); ++i) EXPECT_GT(d.x(static_cast<Eigen::Index>(i), 0), 0.0);
  // With a model's classes the labels index them.
  const std::vector<std::string> model_classes{"accompany", "opposite", "coinciding", "coinciding_deviation"};
  EXPECT_EQ(learn::read_dataset(dir, &model_classes).y.back(), 1);
  // A single step file is refused with what to give instead.
  try {
    (void)learn::read_dataset(dir / "step_000.csv");
    FAIL() << "a step file read as a dataset";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("give the recording's directory"), std::string::npos) << e.what();
  }
  // The model's provenance fingerprints the recording's completed files, not an empty read of the
  // directory (FNV-1a's offset basis).
  const std::string print = learn::file_fingerprint(dir);
  EXPECT_NE(print, "cbf29ce484222325");
  std::ofstream(dir / "step_002.csv.part") << "a step still being written";
  EXPECT_EQ(learn::file_fingerprint(dir), print);
  std::ofstream(dir / "step_001.csv", std::ios::app) << "\n";
  EXPECT_NE(learn::file_fingerprint(dir), print);
  fs::remove_all(dir);
}

TEST(Recording, ACrashMidStepKeepsTheCompletedStepsOnly) {
  const fs::path dir = fresh_dir("crash");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    io::RecordingWriter w(dir, info());
    for (std::uint64_t c = 0; c < 100; ++c) w.push_row(row(c, 0, 2));
    w.end_step(0, true, 100, 0);
    for (std::uint64_t c = 100; c < 150; ++c) w.push_row(row(c, 1, 1));
    w.flush(10.0);   // the partial step's rows are on their way to disk
    ::raise(SIGKILL);  // no destructor, no end of step
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(fs::exists(dir / "step_001.csv.part"));  // what was being written ...
  const io::Recording rec = io::read_recording(dir);  // ... is not read
  ASSERT_EQ(rec.steps.size(), 1u);
  EXPECT_EQ(rec.steps[0].rows.size(), 100u);
  EXPECT_FALSE(fs::exists(dir / "step_001.csv"));
  fs::remove_all(dir);
}

TEST(Recording, TheLoopSideDoesNotAllocate) {
  const fs::path dir = fresh_dir("alloc");
  io::RecordingWriter w(dir, info(), 1024, /*threaded=*/false);  // no writer thread to count
  io::CycleRecord c;
  io::RecordingRow r;
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  for (int i = 0; i < 500; ++i) {
    c.cycle = static_cast<std::uint64_t>(i);
    io::fill_row(c, r);
    w.push_row(r);
  }
  w.end_step(0, true, 500, 0);
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0);
  EXPECT_EQ(g_mallocs.load(), 0);
  // A full queue drops rows (counted by the caller) and keeps room for the step's end.
  for (int i = 0; i < 2000; ++i) w.push_row(r);
  w.drain();
  EXPECT_EQ(w.steps_committed(), 1u);
  fs::remove_all(dir);
}

TEST(Recording, RefusesForeignVersionsAndBadCells) {
  const fs::path dir = fresh_dir("bad");
  {
    io::RecordingWriter w(dir, info());
    for (std::uint64_t c = 0; c < 5; ++c) w.push_row(row(c, 0, 2));
    w.end_step(0, true, 5, 0);
  }
  EXPECT_THROW(io::RecordingWriter(dir, info()), io::InputError);  // the directory holds one
  // A label the manifest does not list: refused at its line.
  {
    std::ifstream in(dir / "step_000.csv");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t at = text.find(",coinciding,");
    text.replace(at, 12, ",pushing,");
    std::ofstream(dir / "step_000.csv") << text;
  }
  try {
    (void)io::read_recording(dir);
    FAIL() << "an unknown label was read";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("step_000.csv:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'pushing'"), std::string::npos) << e.what();
  }
  // Another format version.
  {
    std::ifstream in(dir / io::kRecordingManifest);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("version: 1"), 10, "version: 2");
    std::ofstream(dir / io::kRecordingManifest) << text;
  }
  try {
    (void)io::read_recording(dir);
    FAIL() << "version 2 was read";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reads version 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)io::read_recording(dir / "nowhere"), io::InputError);
  fs::remove_all(dir);
}

TEST(Protocol, ReadsStepsAndRefusesMistakesByKey) {
  const std::vector<std::string> labels{"accompany", "opposite", "coinciding", "coinciding_deviation"};
  const auto parse = [&](const std::string& text) {
    return io::read_protocol(io::parse_yaml(text, "p.yaml"), labels, 4);
  };
  const io::Protocol p = parse(
      "protocol:\n  version: 1\n  steps:\n    - {class: coinciding, target: 1, duration: 6}\n"
      "    - {class: coinciding, target: 0, duration: 8, change: {to: opposite, after: 4}}\n");
  ASSERT_EQ(p.steps.size(), 2u);
  EXPECT_EQ(p.steps[0].label, "coinciding");
  EXPECT_EQ(p.steps[0].target, 1);
  EXPECT_FALSE(p.steps[0].change_to);
  EXPECT_EQ(*p.steps[1].change_to, "opposite");
  EXPECT_DOUBLE_EQ(p.steps[1].change_after, 4.0);
  const auto refused = [&](const std::string& steps, const std::string& words) {
    try {
      (void)parse("protocol:\n  version: 1\n  steps:\n" + steps);
      ADD_FAILURE() << "accepted: " << steps;
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("p.yaml:4"), std::string::npos) << e.what();
    }
  };
  refused("    - {class: pushing, target: 1, duration: 6}\n", "protocol.steps[0].class");
  refused("    - {class: opposite, target: 4, duration: 6}\n", "not an index of targets.candidates");
  refused("    - {class: opposite, target: 1, duration: 0}\n", "duration");
  refused("    - {class: opposite, target: 1, duration: 5, change: {to: coinciding, after: 5}}\n", "inside the step");
  refused("    - {class: opposite, target: 1, duration: 5, change: {to: opposite, after: 2}}\n", "no change");
  refused("    - {class: opposite, target: 1, duration: 5, speed: 2}\n", "unknown key");
  EXPECT_THROW((void)parse("protocol:\n  version: 2\n  steps: []\n"), io::InputError);
}
