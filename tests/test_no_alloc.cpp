// The real-time rule: update() allocates nothing. Counts every global operator new and every malloc
// (Eigen allocates with malloc) over 100 000 updates with 8 candidate targets.
#include "closed_loop.hpp"
#include "rule_model.hpp"

#include <sharc/random.hpp>

#include <gtest/gtest.h>

// Last: it defines the allocation functions the headers above declare.
#include "alloc_counter.hpp"

using namespace sharc;

TEST(RealTime, CounterSeesAnAllocation) {
  // The counter itself must work, or the next test proves nothing.
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  auto* v = new std::vector<int>(100);
  void* m = std::malloc(64);
  g_counting = false;
  delete v;
  std::free(m);
  EXPECT_GE(g_news.load(), 1);
  EXPECT_GE(g_mallocs.load(), 1);
}

TEST(RealTime, UpdateNeverAllocates) {
  ControllerConfig cfg = test::test_config();
  cfg.wrench.lowpass_cutoff = 15.0;
  cfg.wrench.tare_samples = 50;
  cfg.admittance.rotation_enabled = {true, true, true};
  cfg.safety.tracking_error_limit = 0.05;
  std::vector<Vec3> targets;
  for (int i = 0; i < 8; ++i)
    targets.emplace_back(0.4 * std::cos(i * 0.785), 0.4 * std::sin(i * 0.785), 0.1 * (i % 3));
  cfg.targets.candidates = targets;
  Controller controller(cfg, test::rule_model());

  Rng rng(42);
  const auto n = [&rng] { return rng.normal(0.0, 8.0); };
  Input in;
  Output out;
  Vec3 push(10.0, 0.0, 0.0);
  std::vector<Vec3> other(targets.rbegin(), targets.rend());

  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  for (int i = 0; i < 100000; ++i) {
    if (i % 2000 == 0) push = Vec3(n(), n(), 0.3 * n());
    in.wrench_sensor.force = push + Vec3(0.3 * n(), 0.3 * n(), 0.0);
    in.wrench_sensor.torque = Vec3(0.01 * n(), 0.0, 0.02 * n());
    if (i % 9973 == 0) in.wrench_sensor.force.x() = std::nan("");  // fault path too
    if (i % 25000 == 12500) controller.set_candidates(i % 50000 ? other : targets);
    if (i % 30011 == 0) controller.select_target(i % 8);
    if (i % 40009 == 0) controller.set_shared_enabled(i % 80018 != 0);
    if (i % 17011 == 0) controller.request_tare();        // refused or accepted, then the release check
    in.sample_age = i % 7919 == 0 ? -1.0 : 0.0;           // a refused cycle held over the elapsed dt
    in.dt = i % 6007 == 0 ? 0.0 : (i % 3 == 0 ? 0.0005 : 0.0015);  // irregular spacing, and a dt that is not a time
    controller.update(in, out);
    in.pose_measured = out.pose_command;
    // Now and then a robot that does not follow: 0.1 m off for 0.3 s, creeping (the tracking hold, its
    // re-synchronisation and its rest).
    if (i % 11003 < 300) in.pose_measured.position += Vec3(0.1 + 1e-5 * (i % 11003), 0.0, 0.0);
  }
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0) << "operator new called inside update()";
  EXPECT_EQ(g_mallocs.load(), 0) << "malloc called inside update()";
  EXPECT_GT(out.counters.cycles, 99999u);
  EXPECT_GT(out.counters.tracking_holds, 0u);
}

TEST(RealTime, UpdateWithTheVariableLawsAndTheTankNeverAllocates) {
  // Both variable-admittance laws, with a small energy tank that the pushes empty: depletion, the fade,
  // the last-resort share of the autonomy and the refused mass increases all run inside the loop.
  for (AdmittanceLaw law : {AdmittanceLaw::Duchaine, AdmittanceLaw::Lecours}) {
    ControllerConfig cfg = test::test_config();
    cfg.wrench.lowpass_cutoff = 15.0;
    cfg.admittance.law = law;
    cfg.tank.enabled = true;
    cfg.tank.capacity = 0.3;
    cfg.tank.initial = 0.3;
    cfg.tank.fade_level = 0.05;
    cfg.tank.resume_level = 0.1;
    std::vector<Vec3> targets;
    for (int i = 0; i < 8; ++i)
      targets.emplace_back(0.4 * std::cos(i * 0.785), 0.4 * std::sin(i * 0.785), 0.1 * (i % 3));
    cfg.targets.candidates = targets;
    Controller controller(cfg, test::rule_model());
    Rng rng(11);
    const auto n = [&rng] { return rng.normal(0.0, 8.0); };
    Input in;
    Output out;
    Vec3 push(10.0, 0.0, 0.0);
    std::uint64_t depleted = 0;
    g_news = 0;
    g_mallocs = 0;
    g_counting = true;
    for (int i = 0; i < 50000; ++i) {
      if (i % 1000 == 0) push = Vec3(n(), n(), 0.3 * n());
      in.wrench_sensor.force = push + Vec3(0.3 * n(), 0.3 * n(), 0.0);
      if (i % 9973 == 0) in.wrench_sensor.force.x() = std::nan("");
      if (i % 5003 == 0) controller.select_target(i % 8);
      controller.update(in, out);
      depleted += out.tank_depleted;
      in.pose_measured = out.pose_command;
    }
    g_counting = false;
    EXPECT_EQ(g_news.load(), 0) << "operator new called inside update(), law " << to_string(law);
    EXPECT_EQ(g_mallocs.load(), 0) << "malloc called inside update(), law " << to_string(law);
    EXPECT_GT(depleted, 0u) << "the run should empty the tank";
  }
}

TEST(RealTime, UpdateOnALaggingArmNeverAllocates) {
  // The measured pose is the command of 0.28 s ago (a driver's delay): the tracking check's trail of
  // safety.tracking_lag fills, wraps and is searched every cycle; now and then the arm stops (the
  // measured pose freezes) until the tracking hold comes, and is re-synchronised.
  ControllerConfig cfg = test::test_config();
  cfg.safety.release_force = 2.0;
  cfg.safety.release_time = 0.05;
  std::vector<Vec3> targets{Vec3(0.4, 0.2, 0.0), Vec3(0.4, -0.2, 0.0), Vec3(-0.3, 0.0, 0.1)};
  cfg.targets.candidates = targets;
  Controller controller(cfg, test::rule_model());
  Rng rng(7);
  const auto n = [&rng] { return rng.normal(0.0, 20.0); };
  constexpr int kDelay = 280;
  std::vector<Pose> sent(kDelay + 1, Pose{});  // the driver's queue, allocated before the loop
  Input in;
  Output out;
  in.dt = cfg.period;
  Vec3 push = Vec3::Zero();
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  for (int i = 0; i < 60000; ++i) {
    if (i % 1500 == 0) push = i % 3000 == 0 ? Vec3::Zero() : Vec3(n(), n(), 0.0);
    in.wrench_sensor.force = push;
    const bool stopped = i % 15000 > 12000;
    if (!stopped) in.pose_measured = sent[static_cast<std::size_t>(i % (kDelay + 1))];
    controller.update(in, out);
    sent[static_cast<std::size_t>(i % (kDelay + 1))] = out.pose_command;
  }
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0) << "operator new called inside update()";
  EXPECT_EQ(g_mallocs.load(), 0) << "malloc called inside update()";
  EXPECT_GT(out.counters.tracking_holds, 0u) << "the stopped arm should be caught";
}

TEST(RealTime, TakingInLiveChangesNeverAllocates) {
  // Changes are staged between cycles (staging allocates: it validates a copy of the configuration,
  // off the control thread); taking them in, the gradual M and D and the lowered speed limit run
  // inside update() and are counted.
  ControllerConfig cfg = test::test_config();
  cfg.admittance.law = AdmittanceLaw::Lecours;
  cfg.tank.enabled = true;
  std::vector<Vec3> targets;
  for (int i = 0; i < 8; ++i)
    targets.emplace_back(0.4 * std::cos(i * 0.785), 0.4 * std::sin(i * 0.785), 0.1 * (i % 3));
  cfg.targets.candidates = targets;
  Controller controller(cfg, test::rule_model());
  Rng rng(3);
  Input in;
  Output out;
  long taken = 0;
  g_news = 0;
  g_mallocs = 0;
  for (int i = 0; i < 50000; ++i) {
    if (i % 400 == 0) {
      g_counting = false;
      const double d = rng.uniform(60.0, 500.0);
      const std::string error = controller.stage_live([&](LiveParameters& p) {
        p.damping = Vec3(d, 0.8 * d, 1.1 * std::min(d, 450.0));
        p.mass = Vec3::Constant(rng.uniform(4.0, 20.0));
        p.max_velocity = rng.uniform(0.05, cfg.safety.max_velocity);
        p.belief_select = rng.uniform(0.6, 0.95);
        p.shared = i % 1200 != 0;
        return std::string();
      });
      taken += error.empty();
    }
    g_counting = true;
    in.wrench_sensor.force = Vec3(15.0 * std::sin(0.002 * i), 10.0 * std::cos(0.003 * i), 0.0);
    controller.update(in, out);
    in.pose_measured = out.pose_command;
  }
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0) << "operator new called inside update()";
  EXPECT_EQ(g_mallocs.load(), 0) << "malloc called inside update()";
  EXPECT_GT(taken, 100);
}

namespace {
// 100 000 cycles over 8 candidates with `model`: pushes and rests, a NaN sample now and then, a
// selection requested every 30 s. Counts allocations inside update(); returns the last output.
Output run_eight_candidates_counting(const MlpModel& model, std::uint64_t seed, InputLayout& layout) {
  ControllerConfig cfg = test::test_config();
  cfg.wrench.lowpass_cutoff = 15.0;
  cfg.wrench.tare_samples = 50;
  std::vector<Vec3> targets;
  for (int i = 0; i < 8; ++i)
    targets.emplace_back(0.4 * std::cos(i * 0.785), 0.4 * std::sin(i * 0.785), 0.1 * (i % 3));
  cfg.targets.candidates = targets;
  Controller controller(cfg, model);
  layout = controller.intention().layout();
  Rng rng(seed);
  const auto n = [&rng] { return rng.normal(0.0, 8.0); };
  Input in;
  Output out;
  Vec3 push(10.0, 0.0, 0.0);
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  for (int i = 0; i < 100000; ++i) {
    if (i % 1500 == 0) push = i % 3000 ? Vec3::Zero() : Vec3(n(), n(), 0.3 * n());
    in.wrench_sensor.force = push + Vec3(0.3 * n(), 0.3 * n(), 0.0);
    if (i % 9973 == 0) in.wrench_sensor.force.y() = std::nan("");
    if (i % 30011 == 0) controller.select_target(i % 8);
    controller.update(in, out);
    in.pose_measured = out.pose_command;
  }
  g_counting = false;
  return out;
}
}  // namespace

TEST(RealTime, UpdateWithTheDirectionMemoryNeverAllocates) {
  // A model reading the direction memory: every candidate's memory lives in its classification state.
  InputLayout layout{};
  const Output out = run_eight_candidates_counting(test::memory_model(2.0, 0.2), 7, layout);
  EXPECT_EQ(g_news.load(), 0) << "operator new called inside update()";
  EXPECT_EQ(g_mallocs.load(), 0) << "malloc called inside update()";
  EXPECT_GT(out.counters.cycles, 99999u);
  EXPECT_GT(out.counters.targets_selected, 0u);
  EXPECT_EQ(layout, InputLayout::Memory);
}

TEST(RealTime, UpdateWithTheRichInputsNeverAllocates) {
  // A model reading the rich inputs: the force history lives in the controller, the projections are
  // computed per candidate and for the executed path.
  InputLayout layout{};
  const Output out = run_eight_candidates_counting(test::rich_model(), 11, layout);
  EXPECT_EQ(g_news.load(), 0) << "operator new called inside update()";
  EXPECT_EQ(g_mallocs.load(), 0) << "malloc called inside update()";
  EXPECT_GT(out.counters.cycles, 99999u);
  EXPECT_GT(out.counters.targets_selected, 0u);
  EXPECT_EQ(layout, InputLayout::Rich);
}

TEST(RealTime, CopiedControllerStillNeverAllocates) {
  // The candidates live in fixed-capacity storage: growing the candidate set of a copied (or assigned)
  // controller must not allocate inside noexcept code, with the paper's inputs or the rich ones (whose
  // buffer is sized for every candidate when the controller is built, and copied with it).
  for (const MlpModel& model : {test::rule_model(), test::rich_model()}) {
    ControllerConfig cfg = test::test_config();
    cfg.targets.candidates = {Vec3(0.4, 0.0, 0.0)};
    const Controller original(cfg, model);
    Controller copy = original;
    Controller assigned(cfg, model);
    assigned = original;
    std::vector<Vec3> many;
    for (int i = 0; i < 16; ++i) many.emplace_back(0.3 + 0.01 * i, 0.1 * (i % 4), 0.05 * (i % 3));
    Input in;
    in.wrench_sensor.force = Vec3(5.0, 1.0, 0.0);
    Output out;
    g_news = 0;
    g_mallocs = 0;
    g_counting = true;
    for (Controller* c : {&copy, &assigned}) {
      const bool ok = c->set_candidates(many);
      for (int i = 0; i < 100; ++i) c->update(in, out);
      g_counting = false;
      EXPECT_TRUE(ok);
      g_counting = true;
    }
    g_counting = false;
    EXPECT_EQ(g_news.load(), 0) << model.feature_names.size() << " inputs";
    EXPECT_EQ(g_mallocs.load(), 0) << model.feature_names.size() << " inputs";
    EXPECT_EQ(out.candidates.size(), 16u);
  }
}

TEST(RealTime, UpdateWhileLearningTargetsNeverAllocates) {
  // targets.source both: dwells detected, places recorded, merged, promoted, forgotten, the full store
  // replacing places, the candidates refreshed, teaching and forgetting on request, all inside the loop.
  ControllerConfig cfg = test::test_config();
  cfg.targets.source = TargetSource::Both;
  cfg.targets.candidates = {Vec3(0.3, 0.0, 0.0), Vec3(-0.3, 0.0, 0.0)};
  cfg.target_learning.forget_time = 150.0;
  cfg.admittance.damping = Vec3(60.0, 60.0, 60.0);  // quick moves: many dwells in the run
  Controller controller(cfg, test::rule_model());
  // Passive: the robot rests where the hand leaves it, so every rest is a dwell (the candidates are still
  // classified every cycle).
  controller.set_shared_enabled(false);
  Rng rng(5);
  Input in;
  Output out;
  std::size_t most_candidates = 0, most_places = 0;
  Vec3 goal = Vec3::Zero();
  int resting = 0;
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  for (int i = 0; i < 450000; ++i) {
    // The operator pushes with 15 N toward a goal, lets go within 1 cm and rests 1 s there (a dwell),
    // then picks the next: one of four places (they recur and are promoted) or, two times in three, a
    // random one (the store fills and replaces, and forgets).
    const Vec3 to_goal = goal - out.pose_command.position;
    if (resting > 0) {
      in.wrench_sensor.force = Vec3::Zero();
      if (--resting == 0) {
        const int k = static_cast<int>(rng.below(12));
        goal = k < 4 ? Vec3(0.4 * std::cos(k * 1.5708), 0.4 * std::sin(k * 1.5708), 0.0)
                     : Vec3(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), 0.0);
      }
    } else if (to_goal.norm() < 0.01 || (i % 3000) == 2999) {
      resting = 1000;
      in.wrench_sensor.force = Vec3::Zero();
    } else {
      in.wrench_sensor.force = 15.0 * to_goal.normalized();
    }
    if (i % 50021 == 0) controller.teach_target();
    if (i % 220001 == 0) controller.forget_learned_targets();
    if (i % 9973 == 0) in.sample_age = 1.0;  // a stale sample: a hold, which ends any stop
    controller.update(in, out);
    in.sample_age = 0.0;
    in.pose_measured = out.pose_command;
    most_candidates = std::max(most_candidates, out.candidates.size());
    most_places = std::max(most_places, controller.learned_targets().size());
  }
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0) << "operator new called inside update() while learning targets";
  EXPECT_EQ(g_mallocs.load(), 0) << "malloc called inside update() while learning targets";
  EXPECT_GE(most_candidates, 6u) << "the four places should be promoted beside the given two";
  EXPECT_EQ(most_places, kMaxCandidates) << "the random goals should fill the store";
}
