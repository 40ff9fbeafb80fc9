// The browser page's session (src/web/session.hpp), natively: the same code web/ compiles to
// WebAssembly, with the bundled configuration and model.
#include "web/session.hpp"

#include "io/config_yaml.hpp"
#include "io/model_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace sharc;
using sharc::web::Session;

namespace {

ControllerConfig bundled_config() {
  return io::controller_config(io::load_yaml(SHARC_SOURCE_DIR "/config/default.yaml"));
}
MlpModel bundled_model() { return io::load_model(SHARC_SOURCE_DIR "/models/default.json").model; }

bool output_finite(const Output& o) {
  return all_finite(o.pose_command) && o.twist_command.linear.allFinite() && o.twist_command.angular.allFinite() &&
         o.force_base.allFinite() && o.x_target.allFinite();
}

// Past the start-up: 200 samples of taring, then 0.2 s of the release check.
void settle(Session& s) {
  for (int i = 0; i < 5; ++i) s.advance(Session::kMaxStepsPerAdvance);
}

void run(Session& s, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / s.config().period));
  for (int done = 0; done < steps; done += Session::kMaxStepsPerAdvance)
    s.advance(std::min(Session::kMaxStepsPerAdvance, steps - done));
}

}  // namespace

TEST(WebSession, HoldsStillThroughTheStartUp) {
  Session s(bundled_config(), bundled_model());
  const Vec3 start = s.handle();
  EXPECT_EQ(start, Vec3(0.35, 0.0, 0.30));
  EXPECT_EQ(s.output().status, Status::Taring);  // before the first cycle too
  EXPECT_EQ(s.output().mode, Mode::Hold);
  s.advance(100);
  EXPECT_EQ(s.output().status, Status::Taring);
  settle(s);
  EXPECT_EQ(s.output().status, Status::Ok);
  EXPECT_LT((s.handle() - start).norm(), 1e-3);  // only sensor noise inside the 1 N deadband
}

TEST(WebSession, TheMouseSpringPullsTheHandleAsTheAdmittancePredicts) {
  Session s(bundled_config(), bundled_model());
  s.set_shared(false);  // pure admittance: M x'' + D x' = F, nothing autonomous
  settle(s);
  const Vec3 start = s.handle();
  s.grab(start.x() + 0.10, start.y());
  run(s, 1.0);
  // F = k (m - x) with k = 300 N/m, less the 1 N radial deadband: M x'' + D x' + k x = k m - 1 N, whose
  // equilibrium is 1/300 m short of the mouse (0.0967 m) and whose slow pole is
  // (-255 + sqrt(255^2 - 4*10*300)) / 20 = -1.236 /s (the fast one, -24.3 /s, has died out by 1 s):
  // after 1 s, x = 0.0967 (1 - 1.053 e^-1.236) = 0.0672 m, a few mm less for the 15 Hz low-pass.
  const Vec3 moved = s.handle() - start;
  EXPECT_GT(moved.x(), 0.060);
  EXPECT_LT(moved.x(), 0.070);
  EXPECT_LT(std::abs(moved.y()), 2e-3);
  // The spring acted on the handle where it was before the last step (v dt = 0.04 mm earlier).
  EXPECT_NEAR(s.hand_force().x(), 300.0 * (start.x() + 0.10 - s.handle().x()), 300.0 * 0.1 * 0.001);
  EXPECT_EQ(s.hand_force().z(), 0.0);
  s.release();
  s.advance(1);
  EXPECT_EQ(s.hand_force().norm(), 0.0);
}

TEST(WebSession, HostileInputNeverGivesANonFiniteCommand) {
  Session s(bundled_config(), bundled_model());
  settle(s);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  s.grab(nan, 0.0);
  EXPECT_FALSE(s.grabbing());
  s.grab(0.0, inf);
  EXPECT_FALSE(s.grabbing());
  // The core's own messages, and nothing changed.
  EXPECT_EQ(s.set_admittance(nan, 255.0).rfind("admittance.mass[0]: must be > 0 [kg]", 0), 0u);
  EXPECT_EQ(s.set_admittance(10.0, -1.0).rfind("admittance.damping[0]: must be > 0", 0), 0u);
  EXPECT_EQ(s.set_admittance(10.0, 0.0).rfind("admittance.damping[0]: must be > 0", 0), 0u);
  EXPECT_EQ(s.set_admittance(0.1, 255.0).rfind("admittance.damping[0]: damping * period / mass = 2.55", 0), 0u);
  EXPECT_EQ(s.config().admittance.mass, Vec3(10, 10, 10));
  const std::vector<Vec3> bad{Vec3(0.5, nan, 0.3)};
  EXPECT_FALSE(s.set_candidates(bad).empty());
  EXPECT_EQ(s.candidates().size(), 4u);
  const std::vector<Vec3> too_many(kMaxCandidates + 1, Vec3(0.5, 0.1, 0.3));
  EXPECT_NE(s.set_candidates(too_many).find("at most 32"), std::string::npos);
  EXPECT_EQ(s.advance(-5).steps, 0);
  EXPECT_EQ(s.advance(1 << 30).steps, Session::kMaxStepsPerAdvance);
  // Extremes the core accepts: a feather-light, all but undamped handle, yanked from far away.
  ASSERT_EQ(s.set_admittance(1e-300, 1e-300), "");
  settle(s);
  s.grab(5.0, -5.0);
  for (int i = 0; i < 30; ++i) {
    s.advance(Session::kMaxStepsPerAdvance);
    ASSERT_TRUE(output_finite(s.output()));
    EXPECT_LE(s.output().twist_command.linear.norm(), 0.25 + 1e-9);
  }
  EXPECT_EQ(s.output().status, Status::ProtectiveStop);  // 300 N/m over metres: above the 140 N limit
  s.release();
  run(s, 0.5);
  EXPECT_EQ(s.output().status, Status::Ok);
  EXPECT_TRUE(output_finite(s.output()));
}

TEST(WebSession, NewAdmittanceChangesTheRunningControllerKeepingCandidatesModeAndCounters) {
  Session s(bundled_config(), bundled_model());
  settle(s);
  const std::vector<Vec3> two{Vec3(0.6, 0.2, 0.3), Vec3(0.6, -0.2, 0.3)};
  ASSERT_EQ(s.set_candidates(two), "");
  s.set_shared(false);
  settle(s);
  const std::uint64_t cycles = s.output().counters.cycles;
  ASSERT_EQ(s.set_admittance(5.0, 100.0), "");
  EXPECT_EQ(s.config().admittance.mass, Vec3(5, 5, 5));
  EXPECT_EQ(s.config().admittance.damping, Vec3(100, 100, 100));
  EXPECT_FALSE(s.shared());
  ASSERT_EQ(s.controller_candidates().size(), 2u);
  EXPECT_EQ(s.controller_candidates()[1].position, two[1]);
  s.advance(1);
  // Changed in the running controller: no restart, no re-tare, the counters go on.
  EXPECT_EQ(s.output().status, Status::Ok);
  EXPECT_EQ(s.output().counters.cycles, cycles + 1);
  EXPECT_EQ(s.output().mass, Vec3(5, 5, 5));
  EXPECT_EQ(s.output().damping, Vec3(100, 100, 100));
}

TEST(WebSession, WatchModeReachesCandidatesInSharedMode) {
  Session s(bundled_config(), bundled_model());
  s.set_watch(true);
  // Hands off through the start-up hold (taring, then the release check), as at a real start.
  int held = 0;
  for (; s.output().status != Status::Ok && held < 2000; ++held) {
    s.advance(1);
    ASSERT_EQ(s.hand_force().norm(), 0.0) << "step " << held << ", status " << to_string(s.output().status);
    EXPECT_EQ(s.watch_goal(), -1);
  }
  // 200 samples of taring, then 0.2 s of the release check at 1 kHz (the 200th of its cycles is Ok).
  EXPECT_GE(held, 395);
  EXPECT_LE(held, 405);
  run(s, 20.0);
  EXPECT_GE(s.output().counters.targets_selected, 2u);
  EXPECT_GE(s.output().counters.targets_reached, 2u);
  EXPECT_TRUE(output_finite(s.output()));
}

TEST(WebSession, PassiveModeNeverSelectsATarget) {
  Session s(bundled_config(), bundled_model());
  s.set_shared(false);
  s.set_watch(true);
  for (int i = 0; i < 100; ++i) {
    s.advance(Session::kMaxStepsPerAdvance);
    ASSERT_EQ(s.output().selected_target, -1);
    ASSERT_TRUE(s.output().mode == Mode::Passive || s.output().mode == Mode::Hold);
  }
  EXPECT_EQ(s.output().counters.targets_selected, 0u);
  // The operator still gets there, by pushing the whole way.
  run(s, 10.0);
  EXPECT_EQ(s.output().counters.targets_selected, 0u);
  EXPECT_GT((s.handle() - Vec3(0.35, 0.0, 0.30)).norm(), 0.1);
}

TEST(WebSession, PredictionRuleByNameAsTheCoreReadsIt) {
  Session s(bundled_config(), bundled_model());
  EXPECT_EQ(s.config().targets.prediction, PredictionRule::Belief);  // config/default.yaml's
  settle(s);
  s.set_shared(false);
  ASSERT_EQ(s.set_prediction("paper"), "");
  EXPECT_EQ(s.config().targets.prediction, PredictionRule::Paper);
  EXPECT_FALSE(s.shared());  // the mode and the candidates are kept through the restart
  EXPECT_EQ(s.controller_candidates().size(), 4u);
  for (const std::string_view bad : {"", "Paper", "vote", "belief "})
    EXPECT_EQ(s.set_prediction(bad), "targets.prediction: '" + std::string(bad) + "' is not one of paper, belief");
  EXPECT_EQ(s.config().targets.prediction, PredictionRule::Paper);
  ASSERT_EQ(s.set_prediction("belief"), "");
  EXPECT_EQ(s.config().targets.prediction, PredictionRule::Belief);
}

TEST(WebSession, TheBeliefGoesToTheCandidateTheHandPullsToward) {
  // The mouse spring pulling straight at candidate #0 (0.55, 0.25): both rules select #0; under the
  // belief rule the belief, a distribution over the four candidates, gathers on #0 first.
  for (const PredictionRule rule : {PredictionRule::Belief, PredictionRule::Paper}) {
    Session s(bundled_config(), bundled_model());
    ASSERT_EQ(s.set_prediction(to_string(rule)), "");
    settle(s);
    const Vec3 goal = s.candidates()[0];
    double belief_before_selection = 0.0;
    for (int i = 0; i < 40 && s.output().selected_target < 0; ++i) {
      const Vec3 h = s.handle();
      const Vec3 toward = h + 0.06 * (goal - h).normalized();
      s.grab(toward.x(), toward.y());
      s.advance(Session::kMaxStepsPerAdvance);
      double sum = 0.0;
      for (const CandidateState& c : s.controller_candidates()) {
        EXPECT_GE(c.belief, 0.0);
        sum += c.belief;
      }
      EXPECT_NEAR(sum, 1.0, 1e-9);
      belief_before_selection = s.controller_candidates()[0].belief;
    }
    EXPECT_EQ(s.output().selected_target, 0) << to_string(rule);
    if (rule == PredictionRule::Belief) {
      for (std::size_t k = 1; k < 4; ++k)
        EXPECT_GT(belief_before_selection, s.controller_candidates()[k].belief) << " #" << k;
      EXPECT_GE(belief_before_selection, s.config().targets.belief_select);
    } else {
      EXPECT_DOUBLE_EQ(belief_before_selection, 0.25);  // not computed under the paper's rule: uniform
    }
  }
}

TEST(WebSession, TheIiwaStackInterfaceDelaysTheHandleAndRipplesIt) {
  Session s(bundled_config(), bundled_model());
  EXPECT_EQ(s.options().interface, "none");
  EXPECT_NE(s.set_interface("fri").find("is not one of none, iiwa_stack"), std::string::npos);
  EXPECT_EQ(s.options().interface, "none");  // a refused profile leaves the session as it was
  ASSERT_EQ(s.set_interface("iiwa_stack"), "");
  EXPECT_EQ(s.handle(), Vec3(0.35, 0.0, 0.30));  // restarted at the start pose
  s.set_shared(false);
  settle(s);
  const Vec3 start = s.handle();
  s.grab(start.x() + 0.10, start.y());
  // The command moves from the first step of the pull; the handle only 0.28 s later.
  run(s, 0.25);
  EXPECT_LT((s.handle() - start).norm(), 1e-3);
  EXPECT_GT((s.output().pose_command.position - start).x(), 0.005);
  run(s, 0.75);
  EXPECT_GT((s.handle() - start).x(), 0.02);
  // While it moves the arm ripples across the pull (the profile's y amplitude, 1.8 mm peak).
  double y_peak = 0.0;
  for (int i = 0; i < 500; ++i) {
    s.advance(1);
    y_peak = std::max(y_peak, std::abs(s.handle().y() - start.y()));
  }
  EXPECT_GT(y_peak, 0.001);
  EXPECT_LT(y_peak, 0.0025);
  ASSERT_EQ(s.set_interface("none"), "");
  EXPECT_EQ(s.options().interface, "none");
}

TEST(WebSession, LearnedPlacesFromTheHandsStopsAreShownAndOutliveARestart) {
  Session s(bundled_config(), bundled_model());
  EXPECT_NE(s.set_target_source("typed").find("targets.source"), std::string::npos);
  ASSERT_EQ(s.set_target_source("both"), "");
  EXPECT_EQ(s.config().targets.source, TargetSource::Both);
  s.set_shared(false);  // pure admittance: the mouse alone moves the handle
  settle(s);
  const Vec3 start = s.handle();
  const Vec3 place = start + Vec3(0.15, 0.10, 0.0);
  // Two stops at the place, each left back toward the start: a visit each, the second promotes it.
  for (const Vec3& to : {place, start, place, start}) {
    s.grab(to.x(), to.y());
    run(s, 2.5);
  }
  s.release();
  run(s, 0.5);
  // The hand's spring (k = options().spring_stiffness) pulls the handle into the spot at k d / D, so the
  // speed falls below target_learning.dwell_speed, and the dwell begins, dwell_speed D / k short of it
  // (2.55 cm); the place is where the handle stood then.
  const double short_of = s.config().target_learning.dwell_speed * s.config().admittance.damping.x() /
                          s.options().spring_stiffness;
  const double tolerance = short_of + 0.01;
  int near_place = -1;
  for (std::size_t i = 0; i < s.learned_places().size(); ++i)
    if ((s.learned_places()[i].position - place).head<2>().norm() < tolerance) near_place = static_cast<int>(i);
  std::string where;
  for (const PlaceState& p : s.learned_places())
    where += " (" + std::to_string(p.position.x()) + ", " + std::to_string(p.position.y()) + ") " +
             std::to_string(p.visits);
  ASSERT_GE(near_place, 0) << s.learned_places().size() << " learned places, none at the place:" << where;
  EXPECT_TRUE(s.learned_places()[static_cast<std::size_t>(near_place)].promoted);
  EXPECT_GE(s.learned_places()[static_cast<std::size_t>(near_place)].visits, 2U);
  // The controller's candidates: the four given ones first, then the promoted places, marked.
  const auto candidates = s.controller_candidates();
  ASSERT_GT(candidates.size(), 4U);
  for (std::size_t i = 0; i < candidates.size(); ++i) EXPECT_EQ(s.candidate_learned(i), i >= 4) << i;
  bool place_is_candidate = false;
  for (std::size_t i = 4; i < candidates.size(); ++i)
    place_is_candidate = place_is_candidate || (candidates[i].position - place).head<2>().norm() < tolerance;
  EXPECT_TRUE(place_is_candidate);
  EXPECT_EQ(s.candidates().size(), 4U) << "the given ones stay the given ones";
  // A restart of the controller (the rule is not live) keeps what was learned.
  const std::size_t learned = s.learned_places().size();
  ASSERT_EQ(s.set_prediction("paper"), "");
  EXPECT_EQ(s.learned_places().size(), learned);
  EXPECT_EQ(s.controller_candidates().size(), candidates.size());
  ASSERT_EQ(s.set_target_source("given"), "");
  EXPECT_EQ(s.controller_candidates().size(), 4U);
  EXPECT_FALSE(s.candidate_learned(0));
}
