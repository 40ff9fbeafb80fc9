// The adapters of the Output table export every field they do not exclude: the replay table (CSV, and
// the WebAssembly build's columns, one visitor), and the counters' sums.
#include "output_variants.hpp"

#include "io/replay.hpp"
#include "io/step_columns.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <sstream>

using namespace sharc;

namespace {

const std::vector<std::string> kClasses{"accompany", "opposite", "coinciding"};

std::string row_of(const Output& o) {
  std::ostringstream s;
  io::write_step_row(s, 0.5, o, kClasses);
  return s.str();
}

std::set<std::string> field_names() {
  std::set<std::string> names;
  Output::visit_members([&](const FieldInfo& f, auto) { names.insert(std::string(f.name)); });
  return names;
}

}  // namespace

TEST(OutputFields, TheTableNamesEachFieldOnceWithADescription) {
  std::size_t n = 0;
  Output::visit_members([&](const FieldInfo& f, auto) {
    ++n;
    EXPECT_FALSE(f.description.empty()) << f.name;
  });
  EXPECT_EQ(field_names().size(), n);
  std::set<std::string> counters;
  Counters::visit_members([&](const FieldInfo& f, auto) {
    EXPECT_TRUE(counters.insert(std::string(f.name)).second) << f.name;
    EXPECT_FALSE(f.description.empty()) << f.name;
  });
  // Counters holds the decision layer's counters, each visited once.
  DecisionCounters::visit_members([&](const FieldInfo& f, auto) { EXPECT_TRUE(counters.count(std::string(f.name))) << f.name; });
  EXPECT_TRUE(counters.count("tank_depletions"));
}

TEST(OutputFields, ReplayTableExclusionsNameFieldsOfTheTable) {
  const std::set<std::string> names = field_names();
  for (const FieldExclusion& e : io::kStepColumnExclusions) {
    EXPECT_TRUE(names.count(std::string(e.name))) << e.name;
    EXPECT_FALSE(e.reason.empty()) << e.name;
  }
  for (const io::NamedColumns& n : io::kStepColumnNames) EXPECT_TRUE(names.count(std::string(n.field))) << n.field;
}

TEST(OutputFields, ReplayTableWritesEveryFieldItDoesNotExclude) {
  const std::vector<CandidateState> candidates(2);
  const Output reference = test::reference_output(candidates);
  const std::string reference_row = row_of(reference);
  std::ostringstream header;
  io::write_step_header(header, kClasses, candidates.size());
  const auto cells = [](const std::string& line) { return std::count(line.begin(), line.end(), ','); };
  EXPECT_EQ(cells(header.str()), cells(reference_row));
  std::size_t checked = 0;
  test::for_each_output_variant(reference, [&](const test::OutputVariant& v) {
    if (excluded(io::kStepColumnExclusions, v.field)) return;
    EXPECT_NE(row_of(v.output), reference_row) << v.field << ", " << v.what << ": no column shows it";
    ++checked;
  });
  EXPECT_GT(checked, 60u);  // every component, posterior, belief and counter on its own
}

TEST(OutputFields, ReplayTableKeepsTheStreamsColumnNames) {
  std::ostringstream header;
  io::write_step_header(header, kClasses, 2);
  const std::string h = header.str();
  EXPECT_EQ(h.rfind("t,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz,fx,fy,fz,force_norm,distance,angle,p_accompany,p_opposite,"
                    "p_coinciding,behaviour,mode,selected_target,features_target,guidance,tracking_error,belief_0,"
                    "belief_1,status,",
                    0),
            0u)
      << h;
  for (const char* column : {",tank_level,", ",tank_depleted,", ",tank_depletions", ",damping_x,", ",latch,"})
    EXPECT_NE(h.find(column), std::string::npos) << column << " in " << h;
}

TEST(OutputFields, CounterSumsAddEveryCounter) {
  Counters a, b;
  std::uint64_t k = 1;
  Counters::visit_fields(a, [&](const FieldInfo&, std::uint64_t& n) { n = k++; });
  Counters::visit_fields(b, [&](const FieldInfo&, std::uint64_t& n) { n = 100 * k++; });
  Counters sum = a;
  add_fields(sum, b);
  std::vector<std::uint64_t> va, vb, vs;
  Counters::visit_fields(a, [&](const FieldInfo&, std::uint64_t n) { va.push_back(n); });
  Counters::visit_fields(b, [&](const FieldInfo&, std::uint64_t n) { vb.push_back(n); });
  Counters::visit_fields(sum, [&](const FieldInfo&, std::uint64_t n) { vs.push_back(n); });
  ASSERT_EQ(vs.size(), va.size());
  for (std::size_t i = 0; i < vs.size(); ++i) EXPECT_EQ(vs[i], va[i] + vb[i]) << i;
  EXPECT_EQ(sum.tank_depletions, a.tank_depletions + b.tank_depletions);
  EXPECT_EQ(sum.overrides, a.overrides + b.overrides);
}
