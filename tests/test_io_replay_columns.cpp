// What the front ends share besides the CLI (the Python binding): the replay loop over columns in
// memory, its checks, and errors that name the configuration field.
#include "io/config_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/replay.hpp"
#include "io/model_json.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

using namespace sharc;
using namespace sharc::io;

TEST(ConfigFields, AValueErrorNamesItsFieldBesideTheLocatedMessage) {
  try {
    (void)controller_config(parse_yaml("safety:\n  force_limit: -1\n", "c.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "safety.force_limit");
    EXPECT_EQ(e.message(), "safety.force_limit: must be > 0 [N]");
    EXPECT_STREQ(e.what(), "c.yaml:2:16: safety.force_limit: must be > 0 [N]");
  }
  try {
    (void)controller_config(parse_yaml("admittance:\n  mass: [1, 2]\n", "c.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "admittance.mass");
    EXPECT_EQ(e.message(), "admittance.mass: expected a list of 3 numbers");
  }
  try {
    (void)controller_config(parse_yaml("brakes: {}\n", "c.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "brakes");
  }
  // A syntax error is about no field.
  try {
    (void)parse_yaml("safety: [1, 2\n", "c.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(e.field().empty());
  }
}

TEST(StreamColumns, CheckNamesTheRowAndColumnOfTheFirstProblem) {
  std::vector<double> t{0.0, 0.001, 0.002}, x{0.5, 0.5, 0.5}, zero{0.0, 0.0, 0.0}, fx{0.0, std::nan(""), 0.0};
  StreamView v;
  v.rows = 3;
  v.t = {t.data(), 1};
  v.x = v.y = v.z = {x.data(), 1};
  v.fx = {fx.data(), 1};
  v.fy = v.fz = {zero.data(), 1};
  auto p = check_stream(v);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->row, 1u);
  EXPECT_EQ(p->column, "fx");
  EXPECT_EQ(p->message, "fx must be finite (is nan)");
  EXPECT_FALSE(check_stream(v, /*require_finite=*/false).has_value());  // the controller holds on it
  fx[1] = 0.0;
  t[2] = 0.001;
  p = check_stream(v);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->row, 2u);
  EXPECT_EQ(p->column, "t");
  // A strided column (every other value of an interleaved block) reads the values it should.
  std::vector<double> interleaved{0.0, 9.0, 0.001, 9.0, 0.002, 9.0};
  v.t = {interleaved.data(), 2};
  EXPECT_FALSE(check_stream(v).has_value());
  EXPECT_EQ(v.t[2], 0.002);
}

TEST(ReplayInto, EqualsTheCsvReplayOfTheSampleStream) {
  const CsvTable table = read_csv(SHARC_SOURCE_DIR "/data/sample_stream.csv", stream_schema());
  validate_stream(table);
  const MlpModel model = load_model(SHARC_SOURCE_DIR "/models/default.json").model;
  const ControllerConfig config;
  const std::size_t n = table.rows.size(), c = model.num_classes(), k = config.targets.candidates.size();

  // The CSV replay's text, parsed back.
  Controller a(config, model);
  std::ostringstream text;
  const ReplaySummary sa = replay(a, table, text, PoseSource::Command);
  const CsvTable written = parse_csv(text.str(), "replay.csv", [] {
    CsvSchema s;
    s.allow_extra = true;
    s.text_columns = {"behaviour", "mode", "status", "latch"};
    return s;
  }());

  Controller b(config, model);
  const StreamColumns columns = stream_columns(table);
  const ReplayBuffers buffers(n, c, k);
  const ReplayColumns& o = buffers.columns;
  const ReplaySummary sb = replay_into(b, columns.view, PoseSource::Command, o);

  EXPECT_EQ(sa.rows, sb.rows);
  EXPECT_EQ(sa.rows_not_ok, sb.rows_not_ok);
  EXPECT_EQ(sa.mode_switches, sb.mode_switches);
  EXPECT_EQ(sa.counters.targets_selected, sb.counters.targets_selected);
  EXPECT_GE(sb.counters.targets_selected, 1u);
  const int cx = written.column("x"), cvy = written.column("vy"), cp = written.column("p_coinciding"),
            cg = written.column("guidance"), cb = written.column("belief_0"), cs = written.column("selected_target");
  const int ca = written.column("acceleration_command_z"), cm = written.column("force_measured_base_y"),
            ct = written.column("x_target_x"), cr = written.column("release_elapsed"),
            cq = written.column("reached_target"), cl = written.column("saturated");
  ASSERT_GE(cp, 0);
  ASSERT_GE(cb, 0);
  ASSERT_GE(std::min({ca, cm, ct, cr, cq, cl}), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& row = written.rows[i];
    ASSERT_EQ(o.position[3 * i], row[static_cast<std::size_t>(cx)]) << i;  // the text has round-trip precision
    ASSERT_EQ(o.velocity[3 * i + 1], row[static_cast<std::size_t>(cvy)]) << i;
    ASSERT_EQ(o.posteriors[c * i + 2], row[static_cast<std::size_t>(cp)]) << i;
    ASSERT_EQ(o.guidance[i], row[static_cast<std::size_t>(cg)]) << i;
    ASSERT_EQ(o.belief[k * i], row[static_cast<std::size_t>(cb)]) << i;
    ASSERT_EQ(o.selected_target[i], static_cast<int>(row[static_cast<std::size_t>(cs)])) << i;
    ASSERT_EQ(std::string(to_string(static_cast<Status>(o.status[i]))), written.text[i][2]) << i;
    ASSERT_EQ(std::string(to_string(static_cast<Latch>(o.latch[i]))), written.text[i][3]) << i;
    ASSERT_EQ(o.acceleration[3 * i + 2], row[static_cast<std::size_t>(ca)]) << i;
    ASSERT_EQ(o.force_measured[3 * i + 1], row[static_cast<std::size_t>(cm)]) << i;
    ASSERT_EQ(o.x_target[3 * i], row[static_cast<std::size_t>(ct)]) << i;
    ASSERT_EQ(o.release_elapsed[i], row[static_cast<std::size_t>(cr)]) << i;
    ASSERT_EQ(o.reached_target[i], static_cast<int>(row[static_cast<std::size_t>(cq)])) << i;
    ASSERT_EQ(o.saturated[i], row[static_cast<std::size_t>(cl)] != 0.0) << i;
  }
}
