// Targets from demonstration: the dwell detector, the store's clustering, promotion, merging,
// forgetting and capacity, and the controller that learns its candidates from them. Every expected
// value is worked out by hand from the defaults of SHARC_TARGET_LEARNING_PARAMETERS.
#include "closed_loop.hpp"
#include "rule_model.hpp"

#include <sharc/learned_targets.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace sharc;

namespace {
constexpr double kDt = 0.001;

// Feeds `steps` cycles at constant velocity `v` from `p`, returning how many stops were reported; adds
// the visits (stops left turning) to `visits` and the last one's position to `last_visit`.
int feed(DwellDetector& d, Vec3& p, const Vec3& v, int steps, double force = 0.0, bool ok = true,
         int* visits = nullptr, Vec3* last_visit = nullptr, double dt = kDt) {
  int stops = 0;
  for (int i = 0; i < steps; ++i) {
    p += v * dt;
    const DwellEvents e = d.update(dt, p, force, ok);
    stops += e.stopped ? 1 : 0;
    if (e.visit && visits) ++*visits;
    if (e.visit && last_visit) *last_visit = e.left_position;
  }
  return stops;
}
}  // namespace

TEST(DwellDetector, AStopOfDwellTimeIsOneStopAtItsMeanPosition) {
  const TargetLearningConfig cfg;  // dwell_speed 0.03 m/s, dwell_time 0.15 s, move_speed 0.05 m/s
  DwellDetector d(cfg);
  Vec3 p(0.5, 0.1, 0.3);
  // Standing from the first cycle: the stop is reported once its time has passed, not before.
  EXPECT_EQ(feed(d, p, Vec3::Zero(), 149), 0);
  EXPECT_EQ(feed(d, p, Vec3::Zero(), 2), 1);
  EXPECT_NEAR((d.dwell_position() - Vec3(0.5, 0.1, 0.3)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(d.leaving());
  // Standing on, or creeping at 2 cm/s for 2 s (4 cm, under turn_distance): still the same stop.
  EXPECT_EQ(feed(d, p, Vec3::Zero(), 2000), 0);
  EXPECT_EQ(feed(d, p, Vec3(0.02, 0, 0), 2000), 0);
  // Moving at 0.1 m/s: no stop; stopping again: one more.
  EXPECT_EQ(feed(d, p, Vec3(0.1, 0, 0), 1000), 0);
  const Vec3 stop = p;
  EXPECT_EQ(feed(d, p, Vec3::Zero(), 1000, 5.0), 1) << "a hand resting on the handle still stops";
  EXPECT_LT((d.dwell_position() - stop).norm(), 0.002) << "the mean over the stop: the low-passed speed settles within mm";
}

TEST(DwellDetector, AStopIsAVisitWhenTheWayOutTurnsFromTheWayIn) {
  const TargetLearningConfig cfg;  // turn_distance 0.05 m, turn_angle 60 deg
  {
    // In along +x, out along -x (back where it came from): a visit, reported 5 cm out, at the stop.
    DwellDetector d(cfg);
    Vec3 p = Vec3::Zero();
    int visits = 0;
    Vec3 at = Vec3::Zero();
    feed(d, p, Vec3(0.1, 0, 0), 2000);  // 0.2 m in
    const Vec3 stop = p;
    EXPECT_EQ(feed(d, p, Vec3::Zero(), 500), 1);
    feed(d, p, Vec3(-0.1, 0, 0), 490, 0.0, true, &visits);  // 4.9 cm out: not left yet
    EXPECT_EQ(visits, 0);
    EXPECT_TRUE(d.leaving());
    feed(d, p, Vec3(-0.1, 0, 0), 20, 0.0, true, &visits, &at);
    EXPECT_EQ(visits, 1);
    EXPECT_FALSE(d.leaving());
    EXPECT_LT((at - stop).norm(), 0.002);
  }
  {
    // Out at 90 deg to the way in (a corner): a visit; out at 45 deg: a pause on the way.
    for (const auto& [out, expected] : {std::pair{Vec3(0, 0.1, 0), 1}, std::pair{Vec3(0.0707, 0.0707, 0), 0}}) {
      DwellDetector d(cfg);
      Vec3 p = Vec3::Zero();
      int visits = 0;
      feed(d, p, Vec3(0.1, 0, 0), 2000);
      ASSERT_EQ(feed(d, p, Vec3::Zero(), 500), 1);
      feed(d, p, out, 1000, 0.0, true, &visits);
      EXPECT_EQ(visits, expected) << out.transpose();
    }
  }
  {
    // Straight on after the pause (hesitating on the way): left, but no visit.
    DwellDetector d(cfg);
    Vec3 p = Vec3::Zero();
    int visits = 0;
    feed(d, p, Vec3(0.1, 0, 0), 2000);
    ASSERT_EQ(feed(d, p, Vec3::Zero(), 500), 1);
    feed(d, p, Vec3(0.1, 0, 0), 1000, 0.0, true, &visits);
    EXPECT_EQ(visits, 0);
    EXPECT_FALSE(d.leaving());
  }
  {
    // Standing from the first cycle (no way in): nothing says it was passed through, so a visit.
    DwellDetector d(cfg);
    Vec3 p = Vec3::Zero();
    int visits = 0;
    ASSERT_EQ(feed(d, p, Vec3::Zero(), 500), 1);
    feed(d, p, Vec3(0.1, 0, 0), 1000, 0.0, true, &visits);
    EXPECT_EQ(visits, 1);
  }
}

TEST(DwellDetector, TheWayInIsTheSameAtAnyRate) {
  // The way in fades by distance travelled, not by time: an L-shaped approach (0.2 m along +x, then 3 cm
  // along +y) and out along +y is judged alike at 1 kHz and 100 Hz. Of the last 5 cm travelled, 3 cm
  // were along +y, so the way in points about 53 deg from x; out along +y is 37 deg from it: no visit.
  // Out along -x instead turns 127 deg: a visit.
  const TargetLearningConfig cfg;
  for (const double dt : {0.001, 0.01}) {
    const int per_second = static_cast<int>(std::lround(1.0 / dt));
    for (const auto& [out, expected] : {std::pair{Vec3(0, 0.1, 0), 0}, std::pair{Vec3(-0.1, 0, 0), 1}}) {
      DwellDetector d(cfg);
      Vec3 p = Vec3::Zero();
      int visits = 0;
      feed(d, p, Vec3(0.1, 0, 0), 2 * per_second, 0.0, true, nullptr, nullptr, dt);
      feed(d, p, Vec3(0, 0.1, 0), 3 * per_second / 10, 0.0, true, nullptr, nullptr, dt);
      ASSERT_EQ(feed(d, p, Vec3::Zero(), per_second / 2, 0.0, true, nullptr, nullptr, dt), 1) << dt;
      feed(d, p, out, per_second, 0.0, true, &visits, nullptr, dt);
      EXPECT_EQ(visits, expected) << "dt " << dt << " out " << out.transpose();
    }
  }
}

TEST(DwellDetector, LeavingAStopSlowlyArmsTheNextOne) {
  // From one stop to the next 10 cm away at 4 cm/s, above dwell_speed but never above move_speed:
  // leaving the first by turn_distance lets the second count.
  const TargetLearningConfig cfg;
  DwellDetector d(cfg);
  Vec3 p = Vec3::Zero();
  feed(d, p, Vec3(0.1, 0, 0), 2000);
  ASSERT_EQ(feed(d, p, Vec3::Zero(), 500), 1);
  int visits = 0;
  feed(d, p, Vec3(-0.04, 0, 0), 2500, 0.0, true, &visits);  // 10 cm back: the first stop was a visit
  EXPECT_EQ(visits, 1);
  EXPECT_EQ(feed(d, p, Vec3::Zero(), 500), 1) << "the second stop counts";
}

TEST(DwellDetector, SlowMotionAPushAgainstALimitAndHoldsDoNotCount) {
  const TargetLearningConfig cfg;
  {
    DwellDetector d(cfg);
    Vec3 p = Vec3::Zero();
    feed(d, p, Vec3(0.1, 0, 0), 500);
    EXPECT_EQ(feed(d, p, Vec3(0.04, 0, 0), 3000), 0) << "0.04 m/s is above dwell_speed: moving, not stopping";
  }
  {
    DwellDetector d(cfg);
    Vec3 p = Vec3::Zero();
    feed(d, p, Vec3(0.1, 0, 0), 500);
    EXPECT_EQ(feed(d, p, Vec3::Zero(), 3000, 30.0), 0) << "standing under a 30 N push is a stall, not a stop";
  }
  {
    DwellDetector d(cfg);
    Vec3 p = Vec3::Zero();
    feed(d, p, Vec3(0.1, 0, 0), 500);
    // The controller holds (a stale sensor, a protective stop): the robot stands, but not for the operator.
    EXPECT_EQ(feed(d, p, Vec3::Zero(), 100, 0.0, /*ok=*/false), 0);
    // Released, the robot still stands where the hold stopped it: that stop is the hold's, not a dwell.
    EXPECT_EQ(feed(d, p, Vec3::Zero(), 3000), 0);
    // Moving again, then stopping: a stop.
    feed(d, p, Vec3(0.1, 0, 0), 500);
    EXPECT_EQ(feed(d, p, Vec3::Zero(), 3000), 1);
  }
  {
    // A stop, then a hold: the stop is still left (and judged) when the operator goes on.
    DwellDetector d(cfg);
    Vec3 p = Vec3::Zero();
    int visits = 0;
    feed(d, p, Vec3(0.1, 0, 0), 2000);
    ASSERT_EQ(feed(d, p, Vec3::Zero(), 500), 1);
    feed(d, p, Vec3::Zero(), 100, 0.0, /*ok=*/false);
    feed(d, p, Vec3(-0.1, 0, 0), 1000, 0.0, true, &visits);
    EXPECT_EQ(visits, 1);
  }
}

TEST(LearnedTargetStore, ASecondVisitPromotesAPlace) {
  LearnedTargetStore store;  // merge_radius 0.05 m, promote_visits 2
  EXPECT_EQ(store.record_dwell(Vec3(0.5, 0.2, 0.3)), 0);
  ASSERT_EQ(store.size(), 1u);
  EXPECT_EQ(store.places()[0].visits, 1u);
  EXPECT_FALSE(store.places()[0].promoted);
  EXPECT_EQ(store.num_candidates(), 0u) << "one stop is no target yet";
  EXPECT_DOUBLE_EQ(store.places()[0].confidence, 0.5);  // 1 - 2^-1

  // The second visit, 2 cm off: the same place, now at the mean of the two, and a candidate.
  EXPECT_EQ(store.record_dwell(Vec3(0.52, 0.2, 0.3)), 0);
  ASSERT_EQ(store.size(), 1u);
  EXPECT_EQ(store.places()[0].visits, 2u);
  EXPECT_TRUE(store.places()[0].promoted);
  EXPECT_NEAR(store.places()[0].position.x(), 0.51, 1e-15);
  EXPECT_DOUBLE_EQ(store.places()[0].confidence, 0.75);  // 1 - 2^-2
  std::array<Vec3, kMaxCandidates> out{};
  ASSERT_EQ(store.candidates(out), 1u);
  EXPECT_NEAR(out[0].x(), 0.51, 1e-15);

  // A dwell 6 cm away is another place.
  EXPECT_EQ(store.record_dwell(Vec3(0.57, 0.2, 0.3)), 1);
  EXPECT_EQ(store.size(), 2u);
  EXPECT_EQ(store.num_candidates(), 1u);
  // Lower by 8 cm (the hand goes down to grasp): the same place (merge_height 0.1 m); 15 cm above
  // (a shelf): another.
  EXPECT_EQ(store.record_dwell(Vec3(0.51, 0.2, 0.22)), 0);
  EXPECT_EQ(store.places()[0].visits, 3u);
  EXPECT_EQ(store.record_dwell(Vec3(0.51, 0.2, 0.45)), 2);
  EXPECT_EQ(store.size(), 3u);
}

TEST(LearnedTargetStore, PlacesThatComeCloserThanTheRadiusMerge) {
  LearnedTargetStore store;
  store.record_dwell(Vec3(0.0, 0.0, 0.0));   // A
  store.record_dwell(Vec3(0.06, 0.0, 0.0));  // B, 6 cm from A: separate
  ASSERT_EQ(store.size(), 2u);
  // A dwell at 2 cm is a visit to A, whose mean moves to 1 cm: now 5 cm from B, so A and B merge into one
  // place of 3 visits at the visit-weighted mean (2 * 0.01 + 1 * 0.06) / 3.
  EXPECT_EQ(store.record_dwell(Vec3(0.02, 0.0, 0.0)), 0);
  ASSERT_EQ(store.size(), 1u);
  EXPECT_EQ(store.places()[0].visits, 3u);
  EXPECT_NEAR(store.places()[0].position.x(), (2 * 0.01 + 0.06) / 3.0, 1e-15);
  EXPECT_TRUE(store.places()[0].promoted);
}

TEST(LearnedTargetStore, AnUnvisitedPlaceIsForgotten) {
  TargetLearningConfig cfg;
  cfg.forget_time = 10.0;
  LearnedTargetStore store(cfg);
  store.record_dwell(Vec3(0.3, 0.0, 0.3));  // stale
  store.record_dwell(Vec3(0.3, 0.0, 0.3));
  store.record_dwell(Vec3(0.6, 0.0, 0.3));  // visited again below
  store.record_dwell(Vec3(0.6, 0.0, 0.3));
  ASSERT_EQ(store.num_candidates(), 2u);
  for (int i = 0; i < 6000; ++i) store.advance(kDt);  // 6 s
  EXPECT_NEAR(store.places()[0].confidence, 0.75 * (1.0 - 6.0 / 10.0), 1e-9);
  store.record_dwell(Vec3(0.6, 0.0, 0.3));
  const std::uint64_t revision = store.revision();
  for (int i = 0; i < 4500; ++i) store.advance(kDt);  // 10.5 s for the first, 4.5 s for the second
  ASSERT_EQ(store.size(), 1u);
  EXPECT_NEAR(store.places()[0].position.x(), 0.6, 1e-15);
  EXPECT_EQ(store.places()[0].visits, 3u);
  EXPECT_NE(store.revision(), revision) << "readers must see that a candidate went";
  for (int i = 0; i < 6000; ++i) store.advance(kDt);
  EXPECT_EQ(store.size(), 0u);
}

TEST(LearnedTargetStore, TheCapacityIsNeverExceeded) {
  LearnedTargetStore store;
  // A grid of 100 places 10 cm apart; the first eight visited twice (promoted).
  for (int k = 0; k < 8; ++k) store.record_dwell(Vec3(0.1 * k, 0.0, 0.0));
  for (int k = 0; k < 100; ++k) {
    store.record_dwell(Vec3(0.1 * (k % 10), 0.1 * (k / 10), 0.0));
    ASSERT_LE(store.size(), kMaxCandidates);
  }
  EXPECT_EQ(store.size(), kMaxCandidates);
  // The promoted places are the most visited: a full store replaces one-visit places, not them.
  EXPECT_EQ(store.num_candidates(), 8u);
  std::array<Vec3, kMaxCandidates> out{};
  EXPECT_EQ(store.candidates(out), 8u);
  EXPECT_EQ(store.candidates(std::span<Vec3>(out.data(), 3)), 3u) << "never more than the room given";
  EXPECT_TRUE(store.teach(Vec3(5.0, 5.0, 0.0)));
  EXPECT_EQ(store.size(), kMaxCandidates);
  EXPECT_EQ(store.num_candidates(), 9u) << "a taught place is a candidate at once";
}

TEST(LearnedTargetStore, LoadRefusesWhatItCannotHold) {
  LearnedTargetStore store;
  const std::vector<LearnedPlace> good{{Vec3(0.1, 0.2, 0.3), 3, 1.5}, {Vec3(0.4, 0.2, 0.3), 1, 0.0}};
  ASSERT_TRUE(store.load(good));
  EXPECT_EQ(store.num_candidates(), 1u);
  const std::vector<LearnedPlace> too_many(kMaxCandidates + 1, LearnedPlace{Vec3(0.1, 0.2, 0.3), 1, 0.0});
  EXPECT_FALSE(store.load(too_many));
  EXPECT_FALSE(store.load(std::vector<LearnedPlace>{{Vec3(std::nan(""), 0, 0), 1, 0.0}}));
  EXPECT_FALSE(store.load(std::vector<LearnedPlace>{{Vec3(0, 0, 0), 0, 0.0}}));
  EXPECT_FALSE(store.load(std::vector<LearnedPlace>{{Vec3(0, 0, 0), 1, -1.0}}));
  EXPECT_EQ(store.size(), 2u) << "a refused load changes nothing";
  std::array<LearnedPlace, kMaxCandidates> saved{};
  ASSERT_EQ(store.save(saved), 2u);
  EXPECT_EQ(saved[0].position, good[0].position);
  EXPECT_EQ(saved[0].visits, 3u);
  EXPECT_EQ(saved[0].idle, 1.5);
}

TEST(TargetLearningConfig, BadThresholdsAreRefusedByName) {
  TargetLearningConfig cfg;
  cfg.dwell_speed = 0.0;
  EXPECT_THROW(cfg.validate(), ConfigError);
  cfg = TargetLearningConfig{};
  cfg.move_speed = 0.005;  // below dwell_speed
  try {
    cfg.validate();
    FAIL() << "move_speed below dwell_speed accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("target_learning.move_speed"), std::string::npos) << e.what();
  }
  cfg = TargetLearningConfig{};
  cfg.promote_visits = 0;
  EXPECT_THROW(cfg.validate(), ConfigError);
  ControllerConfig c = test::test_config();
  c.targets.learned = {LearnedPlace{Vec3(0.1, 0.2, 0.3), 0, 0.0}};
  EXPECT_THROW(c.validate(), ConfigError);
}

namespace {
// A closed loop whose operator pushes toward `goal` with 15 N, then lets go for `rest` s once within
// 5 mm. Returns the force integral [N s] spent.
double reach(test::Loop& loop, const Vec3& goal, double rest, int max_steps = 20000) {
  double effort = 0.0;
  int steps = 0;
  loop.run(max_steps, [&](const Output& o) {
    ++steps;
    const Vec3 pushed = 15.0 * (goal - o.pose_command.position).normalized();
    effort += pushed.norm() * kDt;
    return pushed;
  }, [&](const Output& o) { return (o.pose_command.position - goal).norm() < 0.005; });
  loop.run(static_cast<int>(rest / kDt), [](const Output&) { return Vec3::Zero(); });
  return effort;
}
}  // namespace

TEST(LearnedTargets, TheControllerLearnsAPlaceOnTheSecondVisitAndSelectsIt) {
  ControllerConfig cfg = test::test_config();
  cfg.targets.source = TargetSource::Learned;
  cfg.targets.candidates = {Vec3(9.0, 9.0, 9.0)};  // given, but not the source
  // Sec. 6's rule: it selects only on a Coinciding push. (The belief of a lone candidate is 1, so the
  // belief rule selects it as soon as the hand is off: the start, once learned, would call the robot back
  // from the place before its second dwell. That is the rule's, typed or learned alike.)
  cfg.targets.prediction = PredictionRule::Paper;
  LearnedTargetStore store(cfg.target_learning);
  Controller controller(cfg, test::rule_model());
  controller.attach_target_store(&store);
  EXPECT_EQ(controller.candidates().size(), 0u) << "a new workcell: no candidates";
  const Vec3 home(0.0, 0.0, 0.0), place(0.3, 0.1, 0.0);
  test::Loop loop(controller, home);
  loop.run(300, [](const Output&) { return Vec3::Zero(); });  // at rest at the start: a stop
  EXPECT_EQ(store.size(), 0u) << "a stop is a visit once it is left, turning";
  EXPECT_TRUE(store.pending_stop().valid);
  reach(loop, place, 0.5);
  EXPECT_EQ(store.size(), 1u) << "the start, left 5 cm toward the place (no way in: a visit)";
  reach(loop, home, 0.5);
  EXPECT_EQ(store.size(), 2u) << "the place, left back the way it came";
  EXPECT_EQ(controller.candidates().size(), 0u) << "one visit each: no candidate yet";
  reach(loop, place, 0.5);
  ASSERT_EQ(controller.candidates().size(), 1u) << "the second visit promotes the start";
  EXPECT_LT((controller.candidates()[0].position - home).norm(), 0.006);
  reach(loop, home, 0.5);
  ASSERT_EQ(controller.candidates().size(), 2u) << "and the place";
  EXPECT_LT((controller.candidates()[1].position - place).norm(), 0.006);
  // The third trip: the controller now predicts the place and carries the operator there.
  bool selected = false;
  loop.run(20000, [&](const Output& o) { return Vec3(15.0 * (place - o.pose_command.position).normalized()); }, [&](const Output& o) {
    selected = selected || (o.selected_target >= 0 &&
                            (o.candidates[static_cast<std::size_t>(o.selected_target)].position - place).norm() < 0.01);
    return (o.pose_command.position - place).norm() < 0.005;
  });
  EXPECT_TRUE(selected) << "a learned candidate is selected like a typed one";
  loop.run(500, [](const Output&) { return Vec3::Zero(); });  // the session ends standing at the place
  ASSERT_TRUE(store.pending_stop().valid);
  const unsigned place_visits = store.places()[1].visits;
  // The controller outlives nothing: a new one on the same store starts with what was learned, and the
  // stop the last session ended in is left (turning) as the next one starts from home: one more visit.
  Controller next(cfg, test::rule_model());
  next.attach_target_store(&store);
  EXPECT_EQ(next.candidates().size(), 2u);
  test::Loop next_loop(next, home);
  next_loop.run(1, [](const Output&) { return Vec3::Zero(); });
  EXPECT_EQ(store.places()[1].visits, place_visits + 1);
  EXPECT_FALSE(store.pending_stop().valid);
  next.forget_learned_targets();
  EXPECT_EQ(next.candidates().size(), 0u);
  EXPECT_EQ(store.size(), 0u);
}

TEST(LearnedTargets, BothPutsTheGivenFirstAndTeachingPromotesAtOnce) {
  ControllerConfig cfg = test::test_config();
  cfg.targets.source = TargetSource::Both;
  cfg.targets.candidates = {Vec3(0.4, 0.0, 0.0)};
  cfg.targets.learned = {LearnedPlace{Vec3(0.0, 0.4, 0.0), 2, 0.0}, LearnedPlace{Vec3(0.0, -0.4, 0.0), 1, 0.0}};
  Controller controller(cfg, test::rule_model());
  ASSERT_EQ(controller.candidates().size(), 2u);
  EXPECT_EQ(controller.candidates()[0].position, Vec3(0.4, 0.0, 0.0));
  EXPECT_EQ(controller.candidates()[1].position, Vec3(0.0, 0.4, 0.0));
  EXPECT_FALSE(controller.teach_target()) << "nothing measured yet";
  test::Loop loop(controller, Vec3(-0.2, 0.0, 0.0));
  loop.run(1, [](const Output&) { return Vec3::Zero(); });
  ASSERT_TRUE(controller.teach_target());
  ASSERT_EQ(controller.candidates().size(), 3u);
  EXPECT_EQ(controller.candidates()[2].position, Vec3(-0.2, 0.0, 0.0));
  EXPECT_TRUE(controller.set_candidates(std::vector<Vec3>{Vec3(0.5, 0.5, 0.0), Vec3(0.6, 0.5, 0.0)}));
  EXPECT_EQ(controller.candidates().size(), 4u);
  // Which are learned: the two given ones first, then the two promoted places; none beyond the end.
  EXPECT_FALSE(controller.candidate_learned(0));
  EXPECT_FALSE(controller.candidate_learned(1));
  EXPECT_TRUE(controller.candidate_learned(2));
  EXPECT_TRUE(controller.candidate_learned(3));
  EXPECT_FALSE(controller.candidate_learned(4));
  cfg.targets.source = TargetSource::Learned;
  Controller learned_only(cfg, test::rule_model());
  ASSERT_EQ(learned_only.candidates().size(), 1u);
  EXPECT_TRUE(learned_only.candidate_learned(0));
  cfg.targets.source = TargetSource::Given;
  Controller given_only(cfg, test::rule_model());
  ASSERT_EQ(given_only.candidates().size(), 1u);
  EXPECT_FALSE(given_only.candidate_learned(0));
}

TEST(LearnedTargets, AWrongLearnedCandidateCostsNoMoreThanTheSameWrongTypedOne) {
  // The operator goes back and forth between home and a goal, resting at each; the only candidates are
  // two wrong ones, 0.3 m to either side of the goal: typed (source given) in one controller, learned and
  // stale (source learned, two old visits each, the fixture since moved) in the other. The learned one goes through the same decision
  // layer, so up to the first dwell the two runs are the same to the bit; after it, the learner can only
  // add the places the operator really visits.
  const Vec3 home(0.0, 0.0, 0.0), goal(0.35, 0.0, 0.0), left(0.35, 0.3, 0.0), right(0.35, -0.3, 0.0);
  ControllerConfig typed_cfg = test::test_config();
  typed_cfg.targets.candidates = {left, right};
  ControllerConfig learned_cfg = typed_cfg;
  learned_cfg.targets.source = TargetSource::Learned;
  learned_cfg.targets.learned = {LearnedPlace{left, 2, 100.0}, LearnedPlace{right, 2, 100.0}};
  Controller typed(typed_cfg, test::rule_model());
  Controller learned(learned_cfg, test::rule_model());
  ASSERT_EQ(learned.candidates().size(), 2u);
  test::Loop a(typed, home), b(learned, home);
  // The first leg starts from rest: the start is a dwell, which refreshes the learned candidates (a new
  // decision, as set_candidates() starts one). Both start their decision there.
  a.run(200, [](const Output&) { return Vec3::Zero(); });
  b.run(200, [](const Output&) { return Vec3::Zero(); });
  ASSERT_TRUE(typed.set_candidates(std::vector<Vec3>{left, right}));
  ASSERT_TRUE(learned.set_candidates(std::vector<Vec3>{}));  // the given set: not the source here
  const double first_typed = reach(a, goal, 0.0);
  const double first_learned = reach(b, goal, 0.0);
  EXPECT_EQ(first_typed, first_learned) << "the same candidate costs the same, learned or typed";
  EXPECT_EQ(a.output.pose_command.position, b.output.pose_command.position);
  double typed_total = first_typed, learned_total = first_learned;
  for (int trip = 0; trip < 3; ++trip) {
    a.run(500, [](const Output&) { return Vec3::Zero(); });
    b.run(500, [](const Output&) { return Vec3::Zero(); });
    typed_total += reach(a, home, 0.5) + reach(a, goal, 0.5);
    learned_total += reach(b, home, 0.5) + reach(b, goal, 0.5);
  }
  EXPECT_LE(learned_total, typed_total * (1.0 + 1e-9));
  EXPECT_EQ(learned.candidates().size(), 4u) << "home and goal were learned beside the wrong two";
}

TEST(LearnedTargets, AResetKeepsTheStopTheRobotStandsInAndForgettingDropsIt) {
  ControllerConfig cfg = test::test_config();
  cfg.targets.source = TargetSource::Learned;
  cfg.targets.prediction = PredictionRule::Paper;
  const Vec3 home(0.0, 0.0, 0.0), place(0.3, 0.1, 0.0);
  {
    LearnedTargetStore store(cfg.target_learning);
    Controller controller(cfg, test::rule_model());
    controller.attach_target_store(&store);
    test::Loop loop(controller, home);
    loop.run(300, [](const Output&) { return Vec3::Zero(); });  // a stop at the start
    reach(loop, place, 0.5);  // the start left (a visit), standing at the place
    ASSERT_EQ(store.size(), 1u);
    ASSERT_TRUE(store.pending_stop().valid);
    // A restart of the controller where the robot stands: the stop is still to be judged.
    controller.reset(loop.output.pose_command);
    loop.run(10, [](const Output&) { return Vec3::Zero(); });
    EXPECT_TRUE(store.pending_stop().valid);
    reach(loop, home, 0.5);
    EXPECT_EQ(store.size(), 2u) << "the place, left back the way it came, is a visit";
  }
  {
    LearnedTargetStore store(cfg.target_learning);
    Controller controller(cfg, test::rule_model());
    controller.attach_target_store(&store);
    test::Loop loop(controller, home);
    loop.run(300, [](const Output&) { return Vec3::Zero(); });
    reach(loop, place, 0.5);
    ASSERT_TRUE(store.pending_stop().valid);
    controller.forget_learned_targets();
    loop.run(10, [](const Output&) { return Vec3::Zero(); });
    EXPECT_FALSE(store.pending_stop().valid) << "forgotten with the places";
    reach(loop, home, 0.5);
    EXPECT_EQ(store.size(), 0u) << "leaving the forgotten stop is no visit (and home's stop is not left yet)";
  }
}
