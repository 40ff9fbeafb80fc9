#pragma once
// Outputs that differ from a reference in one value each, for the tests that an adapter of the Output
// table (SHARC_OUTPUT_FIELDS) exports every field it does not exclude: an adapter that drops a field
// writes the same text for the reference and for the variant that changes that field.
#include "sharc/controller.hpp"

#include <functional>
#include <string>
#include <vector>

namespace sharc::test {

struct OutputVariant {
  std::string field;  //!< the Output field changed
  std::string what;   //!< which value of it ("x", "belief of candidate 1", a counter's name)
  Output output;
};

//! A reference Output with values that no variant repeats: 3 classes, `candidates` (2 of them).
inline Output reference_output(const std::vector<CandidateState>& candidates) {
  Output o;
  o.num_classes = 3;
  o.posteriors[0] = 0.2;
  o.posteriors[1] = 0.3;
  o.posteriors[2] = 0.5;
  o.candidates = candidates;
  return o;
}

namespace detail {
struct Variants {
  const Output& reference;
  std::vector<CandidateState>& changed_candidates;  // the candidates of a variant that changes one
  std::string field;
  std::function<void(const OutputVariant&)> check;

  template <class Change>
  void add(const std::string& what, Change change) {
    Output o = reference;
    change(o);
    check(OutputVariant{field, what, o});
  }
};

inline void vary(Variants& v, Vec3 Output::*m) {
  for (int k = 0; k < 3; ++k) v.add("component " + std::to_string(k), [&](Output& o) { (o.*m)[k] += 1.25; });
}
inline void vary(Variants& v, Pose Output::*m) {
  for (int k = 0; k < 3; ++k) v.add("position " + std::to_string(k), [&](Output& o) { (o.*m).position[k] += 1.25; });
  v.add("orientation", [&](Output& o) { (o.*m).orientation = Quat(0.0, 1.0, 0.0, 0.0); });
}
inline void vary(Variants& v, Twist Output::*m) {
  for (int k = 0; k < 3; ++k) {
    v.add("linear " + std::to_string(k), [&](Output& o) { (o.*m).linear[k] += 1.25; });
    v.add("angular " + std::to_string(k), [&](Output& o) { (o.*m).angular[k] += 1.25; });
  }
}
inline void vary(Variants& v, Features Output::*m) {
  v.add("force_norm", [&](Output& o) { (o.*m).force_norm += 1.25; });
  v.add("angle", [&](Output& o) { (o.*m).angle = 0.75; });
  v.add("distance", [&](Output& o) { (o.*m).distance += 1.25; });
}
inline void vary(Variants& v, Posteriors Output::*m) {
  for (std::size_t k = 0; k < v.reference.num_classes; ++k)
    v.add("class " + std::to_string(k), [&](Output& o) { (o.*m)[k] += 0.125; });
}
inline void vary(Variants& v, std::span<const CandidateState> Output::*m) {
  for (std::size_t i = 0; i < v.reference.candidates.size(); ++i)
    v.add("belief of candidate " + std::to_string(i), [&, i](Output& o) {
      v.changed_candidates.assign(v.reference.candidates.begin(), v.reference.candidates.end());
      v.changed_candidates[i].belief += 0.125;
      o.*m = v.changed_candidates;
    });
}
inline void vary(Variants& v, Counters Output::*m) {
  Counters::visit_members([&](const FieldInfo& info, auto counter) {
    v.add(std::string(info.name), [&](Output& o) { (o.*m).*counter += 7; });
  });
}
inline void vary(Variants& v, double Output::*m) { v.add("value", [&](Output& o) { o.*m += 1.25; }); }
inline void vary(Variants& v, int Output::*m) { v.add("value", [&](Output& o) { o.*m += 3; }); }
inline void vary(Variants& v, bool Output::*m) { v.add("value", [&](Output& o) { o.*m = !(o.*m); }); }
inline void vary(Variants& v, std::size_t Output::*m) { v.add("value", [&](Output& o) { o.*m += 1; }); }
inline void vary(Variants& v, Behaviour Output::*m) { v.add("value", [&](Output& o) { o.*m = Behaviour::Opposite; }); }
inline void vary(Variants& v, Mode Output::*m) { v.add("value", [&](Output& o) { o.*m = Mode::Guiding; }); }
inline void vary(Variants& v, Status Output::*m) { v.add("value", [&](Output& o) { o.*m = Status::ProtectiveStop; }); }
inline void vary(Variants& v, Latch Output::*m) { v.add("value", [&](Output& o) { o.*m = Latch::StaleSensor; }); }
}  // namespace detail

//! Calls `check(variant)` for every value of every field of `reference` changed alone (a variant that
//! changes a candidate's belief is valid during its call only).
inline void for_each_output_variant(const Output& reference, const std::function<void(const OutputVariant&)>& check) {
  std::vector<CandidateState> changed;
  Output::visit_members([&](const FieldInfo& info, auto member) {
    detail::Variants v{reference, changed, std::string(info.name), check};
    detail::vary(v, member);
  });
}

}  // namespace sharc::test
