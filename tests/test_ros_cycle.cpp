// One cycle of sharc_node's loop (ControlCycle), with the clock as an argument: the start-up gate, the
// ages (and the race that made them negative), the watchdog, holds over irregular cycles, the run-time
// requests and their refusals, and that a cycle never allocates (operator new and malloc are counted
// in this binary).
#include "control_cycle.hpp"
#include "recording_tap.hpp"

#include "io/model_json.hpp"
#include "rt_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <unistd.h>
#include <limits>
#include <new>
#include <thread>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

// Counting both doors: operator new (the STL) and malloc (Eigen's dynamic matrices). The default
// operator delete and free() stay, which match what these forward to.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }

namespace {

using namespace sharc;
using namespace sharc::ros1;

constexpr std::int64_t kMs = 1'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ControllerConfig cycle_config() {
  ControllerConfig c;
  c.period = 0.01;
  c.wrench.tare_samples = 0;
  c.wrench.lowpass_cutoff = 0.0;
  c.wrench.force_deadband = 0.5;
  c.safety.release_force = 100.0;  // the start-up check out of the way: the tests push from the start
  c.safety.release_time = 0.0;
  c.safety.stale_timeout = 0.1;
  c.targets.candidates = {Vec3(0.5, 0.3, 0.4), Vec3(0.5, -0.3, 0.4)};
  c.validate();
  return c;
}

// The loop and what its callbacks would write, on one thread (the buffers make no difference here).
struct Rig {
  ControlCycle cycle;
  std::int64_t now_ns = 1000 * kMs;
  Pose pose{Vec3(0.5, 0.0, 0.4), Quat::Identity()};
  std::uint32_t tare_seq = 0;

  explicit Rig(const ControllerConfig& config = cycle_config(), bool with_model = true,
               StampPolicy stamps = StampPolicy::Arrival)
      : cycle(config,
              with_model ? std::optional<MlpModel>(io::load_model(SHARC_SOURCE_DIR "/ros/config/rule_model.json").model)
                         : std::nullopt,
              stamps) {}

  void pose_arrives(const Pose& p, const char* fault = "", std::int64_t lag_ns = 0) {
    PoseSample& s = cycle.pose_in.back();
    s.pose_base = p;
    s.info = SampleInfo{now_ns, lag_ns, true, {}};
    std::snprintf(s.info.fault.data(), s.info.fault.size(), "%s", fault);
    cycle.pose_in.commit();
  }
  void pose_arrives() { pose_arrives(pose); }
  void wrench_arrives(const Vec3& force_sensor, const char* fault = "", std::int64_t lag_ns = 0) {
    WrenchSample& s = cycle.wrench_in.back();
    s.wrench_sensor = Wrench{force_sensor, Vec3::Zero()};
    s.info = SampleInfo{now_ns, lag_ns, true, {}};
    std::snprintf(s.info.fault.data(), s.info.fault.size(), "%s", fault);
    cycle.wrench_in.commit();
  }
  const CycleSnapshot& step() {
    return cycle.step([this] { return CycleTime{now_ns, now_ns}; }, LoopStats{});
  }
  // One cycle `dt_ms` after the previous one of an ideal robot (measured = commanded once commanding)
  // with the given hand force.
  const CycleSnapshot& run(const Vec3* force, std::int64_t dt_ms = 10) {
    pose_arrives();
    if (force) wrench_arrives(*force);
    const CycleSnapshot& s = step();
    if (s.commanding) pose = s.pose_command;
    now_ns += dt_ms * kMs;
    return s;
  }
  // A ~tare request; the loop answers in its next step() (cycle.tare_reply*).
  void tare() { cycle.tare_request.store(++tare_seq); }
  [[nodiscard]] bool tare_answered() const { return cycle.tare_reply_seq.load() == tare_seq; }
};

TEST(RosCycle, NothingIsCommandedBeforeAPoseAndAWrenchHaveArrived) {
  Rig rig;
  const CycleSnapshot& s = rig.step();
  EXPECT_FALSE(s.commanding);
  EXPECT_FALSE(s.controller_ran);
  EXPECT_EQ(s.waiting_for, WaitingFor::PoseAndWrench);
  EXPECT_TRUE(s.watchdog);
  EXPECT_EQ(s.counters.cycles, 0U);  // the controller was not run
  rig.pose_arrives();
  EXPECT_EQ(rig.step().waiting_for, WaitingFor::Wrench);
  EXPECT_FALSE(rig.step().commanding);
  rig.wrench_arrives(Vec3::Zero());
  EXPECT_TRUE(rig.step().commanding);
}

// Poses with an all-zero orientation (what `rostopic pub` sends when only the position is given) are
// never commanded: no command toward the base origin while they last, and no jump or flip at the
// first valid one.
TEST(RosCycle, InvalidFirstPosesAreNeverCommandedAndTheStartDoesNotJump) {
  Rig rig;
  Pose invalid = rig.pose;
  invalid.orientation.coeffs().setZero();
  for (int i = 0; i < 50; ++i) {
    rig.pose_arrives(invalid);
    rig.wrench_arrives(Vec3::Zero());
    const CycleSnapshot& s = rig.step();
    rig.now_ns += 10 * kMs;
    ASSERT_FALSE(s.commanding) << "cycle " << i << " commands (" << s.pose_command.position.transpose()
                               << ") before a valid pose";
    EXPECT_EQ(s.status, Status::InvalidInput);
    EXPECT_EQ(s.waiting_for, WaitingFor::ValidInput);
  }
  // The first valid pose: the first command is that pose, and the motion from it is continuous.
  const Pose measured{Vec3(0.5, 0.0, 0.45), Quat(0.0, 1.0, 0.0, 0.0)};
  rig.pose = measured;
  const Vec3 none = Vec3::Zero();
  const CycleSnapshot& first = rig.run(&none);
  ASSERT_TRUE(first.commanding);
  EXPECT_LT((first.pose_command.position - measured.position).norm(), 1e-12);
  EXPECT_LT(first.pose_command.orientation.angularDistance(measured.orientation), 1e-9);
  Vec3 previous = first.pose_command.position;
  const Vec3 push(0.0, 10.0, 0.0);
  for (int i = 0; i < 100; ++i) {
    const CycleSnapshot& s = rig.run(&push);
    ASSERT_TRUE(s.commanding);
    EXPECT_LE((s.pose_command.position - previous).norm(), 0.25 * 0.01 + 1e-12);  // |v| <= v_max
    previous = s.pose_command.position;
  }
}

TEST(RosCycle, ARefusedSampleHoldsTheControllerAndSaysWhy) {
  Rig rig;
  const Vec3 push(0.0, 10.0, 0.0);
  for (int i = 0; i < 50; ++i) rig.run(&push);
  ASSERT_EQ(rig.run(&push).status, Status::Ok);
  rig.pose_arrives(rig.pose, "pose in frame 'world', expected 'iiwa_link_0'");
  rig.wrench_arrives(push);
  const CycleSnapshot& s = rig.step();
  EXPECT_EQ(s.status, Status::InvalidInput);  // held: the refused pose was not acted on
  EXPECT_EQ(s.mode, Mode::Hold);
  EXPECT_TRUE(s.commanding);                  // a hold from a valid start is a command
  EXPECT_EQ(view(s.pose_fault), "pose in frame 'world', expected 'iiwa_link_0'");
  EXPECT_TRUE(empty(s.wrench_fault));
  // Before the start a refused sample keeps the node from commanding at all.
  Rig fresh;
  fresh.pose_arrives(fresh.pose, "pose.position (500, 0, 450) m is 672.681 m from the base");
  fresh.wrench_arrives(Vec3::Zero());
  EXPECT_FALSE(fresh.step().commanding);
}

// The loop reads the clock after taking the newest samples: one arriving in between would have a
// negative age, which the core refuses (InvalidInput), holding for ~100 ms. Two threads
// as in the node: a producer writing samples stamped with the monotonic clock as fast as it can, and
// the loop stepping with the real clock.
TEST(RosCycle, SamplesArrivingDuringTheCycleNeverGetANegativeAge) {
  ControllerConfig config = cycle_config();
  config.safety.max_dt = 0.1;
  Rig rig(config, /*with_model=*/false);
  std::atomic<bool> stop{false};
  std::atomic<long> written{0};
  const Pose pose = rig.pose;
  std::thread producer([&] {
    while (!stop.load(std::memory_order_relaxed)) {
      PoseSample& p = rig.cycle.pose_in.back();
      p.pose_base = pose;
      p.info = SampleInfo{monotonic_ns(), 0, true, {}};
      rig.cycle.pose_in.commit();
      WrenchSample& w = rig.cycle.wrench_in.back();
      w.wrench_sensor = Wrench{};
      w.info = SampleInfo{monotonic_ns(), 0, true, {}};
      rig.cycle.wrench_in.commit();
      written.fetch_add(1, std::memory_order_relaxed);
    }
  });
  while (written.load() < 10) std::this_thread::yield();
  const auto clock = [] {
    const std::int64_t t = monotonic_ns();
    return CycleTime{t, t};
  };
  double min_age = 1e9;
  long invalid = 0, cycles = 0;
  const std::int64_t t_end = monotonic_ns() + 400 * kMs;
  while (monotonic_ns() < t_end) {
    const CycleSnapshot& s = rig.cycle.step(clock, LoopStats{});
    ++cycles;
    min_age = std::min({min_age, s.wrench_age_s, s.pose_age_s});
    if (s.controller_ran && s.status == Status::InvalidInput) ++invalid;
  }
  stop.store(true);
  producer.join();
  ASSERT_GT(cycles, 1000);
  ASSERT_GT(written.load(), 1000);
  EXPECT_GE(min_age, 0.0) << "a sample older than the clock reading of its own cycle";
  EXPECT_EQ(rig.cycle.step(clock, LoopStats{}).negative_ages, 0U) << "negative ages were clamped: the race is there";
  EXPECT_EQ(invalid, 0) << "spurious holds (invalid_input) in " << cycles << " cycles";
}

TEST(RosCycle, WatchdogTripsJustAfterTheTimeoutAndHolds) {
  Rig rig;
  const Vec3 push(0.0, 10.0, 0.0);
  for (int i = 0; i < 100; ++i) rig.run(&push);
  ASSERT_EQ(rig.run(&push).status, Status::Ok);
  const Vec3 v_before = rig.run(&push).twist_command.linear;
  ASSERT_GT(v_before.norm(), 0.01);  // moving

  // The wrench stream stops: poses keep coming. At 90 ms the watchdog is quiet, past 100 ms it trips.
  const std::int64_t last_wrench = rig.now_ns - 10 * kMs;
  while (rig.now_ns - last_wrench <= 90 * kMs) EXPECT_FALSE(rig.run(nullptr).watchdog);
  rig.now_ns = last_wrench + 101 * kMs;
  const CycleSnapshot& s = rig.run(nullptr);
  EXPECT_TRUE(s.watchdog);
  EXPECT_EQ(s.status, Status::StaleSensor);
  EXPECT_EQ(s.mode, Mode::Hold);
  EXPECT_NEAR(s.wrench_age_s, 0.101, 1e-9);
  // Holding: the commanded motion comes to rest and stays there.
  for (int i = 0; i < 30; ++i) rig.run(nullptr);
  EXPECT_LT(rig.run(nullptr).twist_command.linear.norm(), 1e-9);
  const Vec3 held = rig.pose.position;
  for (int i = 0; i < 20; ++i) rig.run(nullptr);
  EXPECT_LT((rig.pose.position - held).norm(), 1e-12);
}

TEST(RosCycle, StalePoseHoldsToo) {
  Rig rig;
  const Vec3 none = Vec3::Zero();
  for (int i = 0; i < 20; ++i) rig.run(&none);
  // Wrenches keep arriving, poses stop.
  for (int i = 0; i < 12; ++i) {
    rig.wrench_arrives(none);
    rig.step();
    rig.now_ns += 10 * kMs;
  }
  rig.wrench_arrives(none);
  const CycleSnapshot& s = rig.step();
  EXPECT_TRUE(s.watchdog);
  EXPECT_EQ(s.status, Status::StaleSensor);
}

TEST(RosCycle, SensorStampsAgeASampleByItsStamp) {
  Rig rig(cycle_config(), true, StampPolicy::Sensor);
  const Vec3 none = Vec3::Zero();
  for (int i = 0; i < 20; ++i) rig.run(&none);
  ASSERT_EQ(rig.run(&none).status, Status::Ok);
  // The wrench arrives now but was stamped 0.5 s ago (a delayed stream): it is stale on arrival.
  rig.pose_arrives();
  rig.wrench_arrives(none, "", 500 * kMs);
  const CycleSnapshot& s = rig.step();
  EXPECT_NEAR(s.wrench_age_s, 0.5, 1e-9);
  EXPECT_EQ(s.status, Status::StaleSensor);
  // A stamp slightly ahead of the node's clock (within the tolerance the callbacks allow) is age 0,
  // counted, never negative.
  rig.now_ns += 10 * kMs;
  rig.pose_arrives();
  rig.wrench_arrives(none, "", -2 * kMs);
  const CycleSnapshot& t = rig.step();
  EXPECT_EQ(t.wrench_age_s, 0.0);
  EXPECT_EQ(t.negative_ages, 1U);
}

// A hold step is integrated over the time that elapsed, not the nominal period, so a cycle coming
// 5 ms after a late one brakes within max_acceleration. Irregular spacing, alternating refused cycles.
TEST(RosCycle, HoldStepsBrakeWithinTheLimitForAnySpacingOfCycles) {
  ControllerConfig config = cycle_config();
  config.safety.max_dt = 0.05;
  config.safety.release_time = 0.05;
  Rig rig(config);
  const double a_max = config.safety.max_acceleration;
  const Vec3 push(0.0, 40.0, 0.0);
  const Vec3 nan_push(kNaN, 40.0, 0.0);  // a NaN reading: the core refuses the cycle and holds
  double worst_mps2 = 0.0;
  int holds = 0;
  const std::int64_t spacing_ms[] = {15, 5, 10, 20, 2, 12, 5, 1, 30, 5};
  const Vec3 none = Vec3::Zero();
  for (int round = 0; round < 40; ++round) {
    for (int i = 0; i < 6; ++i) rig.run(&none);  // releases the previous round's latch
    for (int i = 0; i < 30; ++i) rig.run(&push);  // back up to speed
    Vec3 v_prev = rig.run(&push).twist_command.linear;
    rig.now_ns -= 10 * kMs;  // the spacing from here on is the test's
    for (std::int64_t dt_ms : spacing_ms) {
      rig.now_ns += dt_ms * kMs;
      rig.pose_arrives();
      rig.wrench_arrives(round % 2 == 0 ? nan_push : Vec3(0.0, 400.0, 0.0));  // refused, or an overload
      const CycleSnapshot& s = rig.step();
      ASSERT_NE(s.status, Status::Ok);
      ++holds;
      const Vec3& v = s.twist_command.linear;
      const double a = (v - v_prev).norm() / (static_cast<double>(dt_ms) * 1e-3);
      worst_mps2 = std::max(worst_mps2, a);
      EXPECT_LE(a, a_max * (1 + 1e-9)) << "round " << round << ": " << to_string(s.status) << " " << dt_ms
                                       << " ms after the previous cycle braked at " << a << " m/s^2";
      v_prev = v;
      rig.pose = s.pose_command;
    }
    rig.now_ns += 10 * kMs;
  }
  EXPECT_EQ(holds, 400);
  EXPECT_GT(worst_mps2, 0.5 * a_max);  // the holds really braked
}

TEST(RosCycle, RequestsReachTheControllerOnTheNextCycleAndRefusalsSayWhy) {
  Rig rig;
  const Vec3 none = Vec3::Zero();
  for (int i = 0; i < 20; ++i) rig.run(&none);
  rig.cycle.shared_request.store(0);
  const CycleSnapshot& s = rig.run(&none);
  EXPECT_FALSE(s.shared_enabled);
  EXPECT_EQ(s.mode, Mode::Passive);
  rig.cycle.shared_request.store(1);
  EXPECT_TRUE(rig.run(&none).shared_enabled);

  CandidateList& c = rig.cycle.candidates_in.back();
  c.count = 3;
  c.positions_base[0] = Vec3(0.4, 0.1, 0.3);
  c.positions_base[1] = Vec3(0.4, -0.1, 0.3);
  c.positions_base[2] = Vec3(0.6, 0.0, 0.3);
  rig.cycle.candidates_in.commit();
  const CycleSnapshot& accepted = rig.run(&none);
  EXPECT_EQ(accepted.num_candidates, 3U);
  EXPECT_EQ(accepted.candidate_sets_accepted, 1U);

  rig.cycle.select_request.store(2);
  EXPECT_EQ(rig.run(&none).selected_target, 2);
  rig.cycle.select_request.store(7);  // no such candidate: refused, counted and described
  const CycleSnapshot& r = rig.run(&none);
  EXPECT_EQ(r.selected_target, 2);
  EXPECT_EQ(r.rejected_requests, 1U);
  EXPECT_EQ(r.last_refused.kind, RequestKind::SelectTarget);
  EXPECT_EQ(r.last_refused.reason, Refusal::NoSuchCandidate);
  EXPECT_EQ(r.last_refused.value, 7);
  EXPECT_EQ(r.last_refused.candidates, 3U);
  rig.cycle.select_request.store(-1);
  EXPECT_EQ(rig.run(&none).selected_target, -1);

  // A set the controller refuses (a coordinate beyond its 1 km bound) is counted, not "accepted".
  CandidateList& far_set = rig.cycle.candidates_in.back();
  far_set.count = 1;
  far_set.positions_base[0] = Vec3(1e6, 0.0, 0.0);
  rig.cycle.candidates_in.commit();
  const CycleSnapshot& far = rig.run(&none);
  EXPECT_EQ(far.rejected_requests, 2U);
  EXPECT_EQ(far.last_refused.kind, RequestKind::Candidates);
  EXPECT_EQ(far.candidate_sets_accepted, 1U);
  EXPECT_EQ(far.num_candidates, 3U);  // the old set stays
}

// A tare requested while pushing 10 N is refused: with the push as the new zero, letting go would
// drive the robot at 10 / 255 m/s.
TEST(RosCycle, TareWhilePushingIsRefusedAndNothingDriftsAfterwards) {
  ControllerConfig config = cycle_config();
  config.wrench.tare_samples = 20;
  config.safety.release_force = 2.0;  // a 10 N push is a hand on the sensor
  config.safety.release_time = 0.2;
  config.wrench.force_deadband = 0.0;
  config.shared.enabled = false;  // pure admittance: any motion after letting go is the drift
  Rig rig(config);
  const Vec3 none = Vec3::Zero();
  for (int i = 0; i < 60; ++i) rig.run(&none);  // start-up tare and release check
  ASSERT_EQ(rig.run(&none).status, Status::Ok);
  const Vec3 push(0.0, 10.0, 0.0);
  for (int i = 0; i < 50; ++i) rig.run(&push);
  rig.tare();
  const CycleSnapshot& refused = rig.run(&push);
  ASSERT_TRUE(rig.tare_answered());
  EXPECT_EQ(rig.cycle.tare_reply.load(), TareReply::RefusedForce);
  EXPECT_NEAR(rig.cycle.tare_reply_force_N.load(), 10.0, 1e-9);
  EXPECT_EQ(refused.last_refused.reason, Refusal::ForceAboveRelease);
  EXPECT_EQ(refused.status, Status::Ok);  // nothing changed
  // The hand lets go: the robot comes to rest and stays there.
  for (int i = 0; i < 100; ++i) rig.run(&none);
  const Vec3 rest = rig.pose.position;
  for (int i = 0; i < 200; ++i) {
    const CycleSnapshot& s = rig.run(&none);
    ASSERT_LT(s.twist_command.linear.norm(), 1e-6) << "drifting " << i * 10 << " ms after letting go";
  }
  EXPECT_LT((rig.pose.position - rest).norm(), 1e-6);

  // Hands off, the tare is accepted, and it ends in the release check, not in `ok` at once.
  rig.tare();
  EXPECT_EQ(rig.run(&none).status, Status::Taring);
  EXPECT_EQ(rig.cycle.tare_reply.load(), TareReply::Accepted);
  Status s = Status::Taring;
  int cycles = 0;
  while (s == Status::Taring && cycles++ < 100) s = rig.run(&none).status;
  EXPECT_EQ(s, Status::AwaitingRelease);
  while (s == Status::AwaitingRelease && cycles++ < 200) s = rig.run(&none).status;
  EXPECT_EQ(s, Status::Ok);
}

TEST(RosCycle, ATareBeforeTheStartIsRefused) {
  Rig rig;
  rig.tare();
  rig.step();
  ASSERT_TRUE(rig.tare_answered());
  EXPECT_EQ(rig.cycle.tare_reply.load(), TareReply::RefusedNotCommanding);
}

TEST(RosCycle, HoldsShowTheForceTheOperatorStillApplies) {
  ControllerConfig config = cycle_config();
  config.safety.release_time = 0.2;
  Rig rig(config);
  const Vec3 none = Vec3::Zero();
  for (int i = 0; i < 20; ++i) rig.run(&none);
  const Vec3 spike(0.0, 200.0, 0.0);
  ASSERT_EQ(rig.run(&spike).status, Status::ProtectiveStop);
  const Vec3 push(0.0, 10.0, 0.0);
  const CycleSnapshot& s = rig.run(&push);
  EXPECT_EQ(s.status, Status::ProtectiveStop);
  EXPECT_EQ(s.force_base.norm(), 0.0);  // not acted on ...
  EXPECT_TRUE(s.force_measured_base.isApprox(push));  // ... but shown: this is why it does not release
  EXPECT_EQ(s.latch, Latch::ProtectiveStop);
}

TEST(RosCycle, ACycleNeverAllocates) {
  ControllerConfig config = cycle_config();
  config.wrench.tare_samples = 5;
  config.safety.release_force = 2.0;  // the tare under a push below is refused
  config.targets.source = TargetSource::Both;  // dwells, teaching and the learned candidates on the path
  Rig rig(config);
  const Vec3 goal = rig.cycle.controller().candidates()[1].position;
  const Vec3 none = Vec3::Zero();
  for (int i = 0; i < 10; ++i) rig.run(&none);  // initialisation, the start-up tare and release check
  g_allocations.store(0);
  g_counting.store(true);
  bool selected = false;
  bool stale = false;
  bool refused = false;
  for (int i = 0; i < 600; ++i) {
    // Every path: pushing (deciding, selecting, active), requests, candidate changes, refusals, a
    // stale gap, refused samples, tares.
    const Vec3 f = i < 300 ? Vec3(12.0 * (goal - rig.pose.position).normalized()) : none;
    if (i == 350) rig.cycle.shared_request.store(0);
    if (i == 360) rig.cycle.shared_request.store(1);
    if (i == 370) {
      CandidateList& c = rig.cycle.candidates_in.back();
      c.count = 2;
      c.positions_base[0] = Vec3(0.4, 0.2, 0.3);
      c.positions_base[1] = Vec3(0.4, -0.2, 0.3);
      rig.cycle.candidates_in.commit();
    }
    if (i == 380) rig.cycle.select_request.store(1);
    if (i == 385) rig.cycle.select_request.store(9);
    if (i == 200 || i == 390) rig.tare();
    // The target services' requests, and a live change (staged off the loop, where it may allocate:
    // only the loop's side of it is counted).
    if (i == 320) rig.cycle.targets.teach.request.store(1);
    if (i == 330) rig.cycle.targets.save.request.store(1);
    if (i == 340) rig.cycle.targets.forget.request.store(1);
    if (i == 250) {
      g_counting.store(false);
      EXPECT_EQ(rig.cycle.stage_live([](LiveParameters& p) {
        p.damping = Vec3::Constant(100.0);
        return std::string();
      }), "");
      g_counting.store(true);
    }
    if (i >= 460 && i < 470) {
      rig.pose_arrives(rig.pose, "pose in frame 'world', expected 'iiwa_link_0'");
      rig.wrench_arrives(none);
      refused = refused || rig.step().status == Status::InvalidInput;
      rig.now_ns += 10 * kMs;
      continue;
    }
    const CycleSnapshot& snap = rig.run(i >= 400 && i < 450 ? nullptr : &f, i % 3 == 0 ? 13 : 9);
    selected = selected || snap.selected_target == 1;
    stale = stale || snap.status == Status::StaleSensor;
  }
  g_counting.store(false);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(selected);  // the paths above were really taken
  EXPECT_TRUE(stale);
  EXPECT_TRUE(refused);
  EXPECT_GE(rig.step().rejected_requests, 2U);  // the bad selection and the tare under a push
  EXPECT_EQ(rig.cycle.targets.teach.reply_seq.load(), 1U);
  EXPECT_EQ(static_cast<TargetReply>(rig.cycle.targets.teach.reply.load()), TargetReply::Done);
  EXPECT_EQ(rig.cycle.targets.forget.reply_seq.load(), 1U);
  EXPECT_EQ(rig.step().live.damping, Vec3::Constant(100.0));
}

}  // namespace

// The recorder's part of the loop: one row per cycle of a step, labelled as asked, its time the loop's
// clock, a stopped step dropped, and nothing allocated in the loop (the writer has no thread here:
// what it formats and writes is counted separately).
TEST(RosCycle, TheRecordingTapWritesOneRowPerCycleWithoutAllocating) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("sharc_tap_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  io::RecordingInfo info;
  info.labels = {"accompany", "opposite", "coinciding"};
  info.rate_hz = 100.0;
  io::RecordingWriter writer(dir, info, 4096, /*threaded=*/false);
  Rig rig;
  RecordingTap tap;
  const Vec3 push(8.0, 0.0, 0.0);
  const auto cycle = [&](int n) {
    for (int i = 0; i < n; ++i) {
      rig.pose_arrives();
      rig.wrench_arrives(push);
      const CycleSnapshot& s = rig.step();
      tap.on_cycle(s, rig.cycle.controller().operator_wrench_base());
      if (s.commanding) rig.pose = s.pose_command;
      rig.now_ns += 10 * kMs + (i % 3) * kMs;  // an irregular loop: t must follow it
    }
  };
  cycle(20);  // started, not recording: no rows
  tap.set_writer(&writer);
  g_allocations.store(0);
  g_counting.store(true);
  tap.command({0, 2, false, 1});
  cycle(50);
  tap.command({0, 1, false, 2});  // the operator marks a change
  cycle(30);
  tap.command({1, 0, false, 3});
  cycle(40);
  tap.command({2, 0, false, 4});
  cycle(10);
  tap.command({-1, 0, true, 5});  // stopped: step 2 dropped
  cycle(5);
  g_counting.store(false);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(tap.acked(), 5u);
  EXPECT_EQ(tap.cycles_recorded(), 130u);
  writer.drain();
  const io::Recording rec = io::read_recording(dir);
  ASSERT_EQ(rec.steps.size(), 2u);
  ASSERT_EQ(rec.steps[0].rows.size(), 80u);
  ASSERT_EQ(rec.steps[1].rows.size(), 40u);
  EXPECT_EQ(rec.listed[0].cycles, 80u);
  using C = io::RecordingColumn;
  double t_prev = -1.0, cycle_prev = -1.0;
  for (const auto& step : rec.steps) {
    for (const io::RecordingRow& r : step.rows) {
      if (cycle_prev >= 0.0) {
        EXPECT_EQ(r[C::cycle], cycle_prev + 1.0);  // consecutive: no cycle lost
        const double dt = r[C::t] - t_prev;
        EXPECT_TRUE(std::abs(dt - 0.010) < 1e-9 || std::abs(dt - 0.011) < 1e-9 || std::abs(dt - 0.012) < 1e-9) << dt;
      }
      t_prev = r[C::t];
      cycle_prev = r[C::cycle];
      EXPECT_EQ(r[C::zero_force], 0.0);
      EXPECT_NEAR(r[C::wrench_sensor_fx], 8.0, 1e-9);
    }
  }
  EXPECT_EQ(rec.steps[0].rows.front()[C::t], 0.0);
  EXPECT_EQ(rec.steps[0].rows[49][C::label], 2.0);
  EXPECT_EQ(rec.steps[0].rows[50][C::label], 1.0);
  EXPECT_EQ(rec.steps[1].rows[0][C::label], 0.0);
  EXPECT_FALSE(fs::exists(dir / "step_002.csv"));
  fs::remove_all(dir);
}
