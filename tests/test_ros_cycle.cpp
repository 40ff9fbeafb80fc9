// One cycle of sharc_node's loop (ControlCycle), with time as an argument: the watchdog, the run-time
// requests, and that a cycle never allocates (operator new and malloc are counted in this binary).
#include "control_cycle.hpp"

#include "io/model_json.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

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

ControllerConfig cycle_config() {
  ControllerConfig c;
  c.period = 0.01;
  c.wrench.tare_samples = 0;
  c.wrench.lowpass_cutoff = 0.0;
  c.wrench.force_deadband = 0.5;
  c.safety.release_time = 0.0;
  c.safety.stale_timeout = 0.1;
  c.targets.candidates = {Vec3(0.5, 0.3, 0.4), Vec3(0.5, -0.3, 0.4)};
  c.validate();
  return c;
}

struct Rig {
  ControlCycle cycle;
  std::int64_t now_ns = 1000 * kMs;
  Pose pose{Vec3(0.5, 0.0, 0.4), Quat::Identity()};

  explicit Rig(bool with_model = true)
      : cycle(cycle_config(), with_model ? std::optional<MlpModel>(
                                               io::load_model(SHARC_SOURCE_DIR "/ros/config/rule_model.json").model)
                                         : std::nullopt) {}

  // What the callbacks do on a message (same thread here; the buffers make no difference).
  void pose_arrives() {
    PoseSample& s = cycle.pose_in.back();
    s.pose_base = pose;
    s.received_ns = now_ns;
    s.valid = true;
    cycle.pose_in.commit();
  }
  void wrench_arrives(const Vec3& force_sensor) {
    WrenchSample& s = cycle.wrench_in.back();
    s.wrench_sensor = Wrench{force_sensor, Vec3::Zero()};
    s.received_ns = now_ns;
    s.valid = true;
    cycle.wrench_in.commit();
  }
  // One 10 ms cycle of an ideal robot (measured = commanded) with the given hand force.
  const CycleSnapshot& run(const Vec3* force) {
    pose_arrives();
    if (force) wrench_arrives(*force);
    const CycleSnapshot& s = cycle.step(now_ns, now_ns, LoopStats{});
    if (s.have_state) pose = s.pose_command_base;
    now_ns += 10 * kMs;
    return s;
  }
};

TEST(RosCycle, NothingIsCommandedBeforeTheFirstPose) {
  Rig rig;
  const CycleSnapshot& s = rig.cycle.step(rig.now_ns, rig.now_ns, LoopStats{});
  EXPECT_FALSE(s.have_state);
  EXPECT_TRUE(s.watchdog);
  EXPECT_EQ(s.counters.cycles, 0U);  // the controller was not run
}

TEST(RosCycle, WatchdogTripsJustAfterTheTimeoutAndHolds) {
  Rig rig;
  const Vec3 push(0.0, 10.0, 0.0);
  for (int i = 0; i < 100; ++i) rig.run(&push);
  ASSERT_EQ(rig.run(&push).status, Status::Ok);
  const Vec3 v_before = rig.run(&push).twist_command_base.linear;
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
  EXPECT_LT(rig.run(nullptr).twist_command_base.linear.norm(), 1e-9);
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
    rig.cycle.step(rig.now_ns, rig.now_ns, LoopStats{});
    rig.now_ns += 10 * kMs;
  }
  rig.wrench_arrives(none);
  const CycleSnapshot& s = rig.cycle.step(rig.now_ns, rig.now_ns, LoopStats{});
  EXPECT_TRUE(s.watchdog);
  EXPECT_EQ(s.status, Status::StaleSensor);
}

TEST(RosCycle, RequestsReachTheControllerOnTheNextCycle) {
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
  EXPECT_EQ(rig.run(&none).num_candidates, 3U);

  rig.cycle.select_request.store(2);
  EXPECT_EQ(rig.run(&none).selected_target, 2);
  rig.cycle.select_request.store(7);  // no such candidate: refused and counted
  const CycleSnapshot& r = rig.run(&none);
  EXPECT_EQ(r.selected_target, 2);
  EXPECT_EQ(r.rejected_requests, 1U);
  rig.cycle.select_request.store(-1);
  EXPECT_EQ(rig.run(&none).selected_target, -1);
}

TEST(RosCycle, PushTowardACandidateSelectsItAndTheLoopGetsThere) {
  Rig rig;
  const Vec3 goal = rig.cycle.controller().candidates()[0].position;
  const Vec3 none = Vec3::Zero();
  for (int i = 0; i < 5; ++i) rig.run(&none);  // the start-up release check: hands off first
  int selected = -1;
  int reached = -1;
  for (int i = 0; i < 1500 && reached < 0; ++i) {
    // A hand pushing toward the goal until the controller has chosen it, then accompanying.
    const Vec3 f = selected < 0 ? Vec3(12.0 * (goal - rig.pose.position).normalized()) : Vec3::Zero();
    const CycleSnapshot& s = rig.run(&f);
    if (s.selected_target >= 0) selected = s.selected_target;
    reached = s.last_reached_target;
  }
  EXPECT_EQ(selected, 0);
  EXPECT_EQ(reached, 0);
  EXPECT_LT((rig.pose.position - goal).norm(), 0.03);
}

TEST(RosCycle, ACycleNeverAllocates) {
  Rig rig;
  const Vec3 goal = rig.cycle.controller().candidates()[1].position;
  const Vec3 none = Vec3::Zero();
  rig.run(&none);  // initialisation (the first cycle) is excluded, and the start-up release check
  g_allocations.store(0);
  g_counting.store(true);
  bool selected = false;
  bool stale = false;
  for (int i = 0; i < 600; ++i) {
    // Every path: pushing (deciding, selecting, active), requests, candidate changes, a stale gap.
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
    if (i == 390) rig.cycle.tare_request.store(true);
    const CycleSnapshot& snap = rig.run(i >= 400 && i < 450 ? nullptr : &f);
    selected = selected || snap.selected_target == 1;
    stale = stale || snap.status == Status::StaleSensor;
  }
  g_counting.store(false);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(selected);  // the paths above were really taken
  EXPECT_TRUE(stale);
}

}  // namespace
