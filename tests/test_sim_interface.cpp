// The robot's interface between command and measured pose (sim/interface.hpp): the delay line, the
// ripple, the profiles, the `interface` section, no allocation in the loop, and the tracking check
// on an arm behind the iiwa_stack profile.
#include "io/config_yaml.hpp"
#include "io/error.hpp"
#include "sharc/controller.hpp"
#include "sim/interface.hpp"
#include "sim/interface_config.hpp"

#include <gtest/gtest.h>

#include <cmath>

// Last: it defines the allocation functions the headers above declare.
#include "alloc_counter.hpp"

using namespace sharc;
using namespace sharc::sim;

namespace {
constexpr double kDt = 0.001;

InterfaceConfig delay_only(double delay) {
  InterfaceConfig c;
  c.profile = "custom";
  c.delay = delay;
  return c;
}

Pose at(const Vec3& p) {
  Pose pose;
  pose.position = p;
  return pose;
}

// An arm that can be stopped: blocked, or its driver dead, the measured pose stays where it was.
class StoppableArm final : public Plant {
 public:
  void reset(const Pose& start) override { robot_.reset(start); }
  void command(const Pose& pose, const Twist& twist) override {
    if (!stopped) robot_.command(pose, twist);
  }
  void step(double dt, const Wrench& hand) override { robot_.step(dt, hand); }
  [[nodiscard]] Pose pose() const override { return robot_.pose(); }
  [[nodiscard]] Twist twist() const override { return stopped ? Twist{} : robot_.twist(); }
  [[nodiscard]] Wrench sensed_wrench() const override { return robot_.sensed_wrench(); }
  [[nodiscard]] double time() const override { return robot_.time(); }
  bool stopped = false;

 private:
  IdealPlant robot_;
};
}  // namespace

TEST(InterfacePlant, TheArmReceivesEachCommandTheDelayLater) {
  InterfacePlant plant(std::make_unique<IdealPlant>(), delay_only(0.28), kDt);
  EXPECT_EQ(plant.delay_steps(), 280);
  plant.reset(at(Vec3(0.5, 0.0, 0.4)));
  std::vector<Vec3> sent;
  for (int i = 0; i < 1000; ++i) {
    plant.step(kDt, Wrench{});
    // The ideal arm is at the command sent 280 steps before the last one (the start before any).
    const Vec3 expected = i >= 281 ? sent[static_cast<std::size_t>(i - 281)] : Vec3(0.5, 0.0, 0.4);
    ASSERT_EQ(plant.pose().position, expected) << i;
    sent.push_back(Vec3(0.5 + 1e-4 * i, 0.0, 0.4));
    plant.command(at(sent.back()), Twist{});
  }
}

TEST(InterfacePlant, TheIiwaStackArmRipplesWhileItMovesAndNotAtRest) {
  const InterfaceConfig c = interface_profile("iiwa_stack");
  InterfacePlant plant(std::make_unique<IdealPlant>(), c, kDt);
  plant.reset(at(Vec3(0.5, 0.0, 0.4)));
  const Vec3 v(0.05, 0.05, 0.0);  // 7 cm/s
  Vec3 sum2 = Vec3::Zero(), peak = Vec3::Zero();
  int n = 0;
  std::vector<Vec3> sent;
  double rest_peak = 0.0;
  for (int i = 0; i < 6000; ++i) {
    const bool moving = i < 4000;
    plant.step(kDt, Wrench{});
    const Vec3 x = moving ? Vec3(0.5, 0.0, 0.4) + v * (i * kDt) : sent.back();
    sent.push_back(x);
    Twist tw;
    tw.linear = moving ? v : Vec3::Zero();
    plant.command(at(x), tw);
    if (i >= 1000 && i < 4000) {  // moving, the ripple faded in: off the command of 0.28 s ago
      const Vec3 e = plant.pose().position - sent[static_cast<std::size_t>(i - 281)];
      sum2 += e.cwiseAbs2();
      peak = peak.cwiseMax(e.cwiseAbs());
      ++n;
    }
    if (i > 4000 + 280 + 150) rest_peak = std::max(rest_peak, (plant.pose().position - sent.back()).norm());
  }
  const Vec3 rms = (sum2 / n).cwiseSqrt();
  // The lab's figures: 0.3-0.7 mm rms in x, 1.2-1.4 mm in y while moving.
  EXPECT_GT(rms.x(), 0.0003);
  EXPECT_LT(rms.x(), 0.0007);
  EXPECT_GT(rms.y(), 0.0012);
  EXPECT_LT(rms.y(), 0.0014);
  EXPECT_NEAR(peak.y(), c.ripple_amplitude.y(), 1e-5);
  EXPECT_EQ(rms.z(), 0.0);
  EXPECT_EQ(rest_peak, 0.0);  // at rest the arm is where it was sent
}

TEST(InterfacePlant, ADirectInterfaceIsThePlantItself) {
  auto robot = std::make_unique<IdealPlant>();
  Plant* raw = robot.get();
  EXPECT_EQ(behind_interface(std::move(robot), interface_profile("none"), kDt).get(), raw);
  EXPECT_TRUE(interface_profile("none").direct());
  EXPECT_FALSE(interface_profile("iiwa_stack").direct());
  EXPECT_THROW((void)interface_profile("fri"), std::invalid_argument);
}

TEST(InterfacePlant, CommandAndStepAllocateNothing) {
  InterfacePlant plant(std::make_unique<IdealPlant>(), interface_profile("iiwa_stack"), kDt);
  plant.reset(at(Vec3(0.5, 0.0, 0.4)));
  Twist tw;
  tw.linear = Vec3(0.1, 0.0, 0.0);
  g_news = 0;
  g_counting = true;
  for (int i = 0; i < 5000; ++i) {
    plant.command(at(Vec3(0.5 + 1e-4 * i, 0.0, 0.4)), tw);
    plant.step(kDt, Wrench{});
  }
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0);
}

TEST(InterfaceSection, AProfileGivesItsValuesAndRefusesContradictingKeys) {
  const auto doc = io::parse_yaml("interface:\n  profile: iiwa_stack\n  delay: 0.28\n", "t.yaml");
  const InterfaceConfig c = interface_config(doc);
  EXPECT_EQ(c.delay, 0.28);
  EXPECT_EQ(c.ripple_amplitude.y(), 0.0018);
  try {
    (void)interface_config(io::parse_yaml("interface:\n  profile: iiwa_stack\n  delay: 0.1\n", "t.yaml"));
    FAIL() << "a delay that contradicts the profile was taken";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.field(), "interface.delay");
    EXPECT_NE(std::string(e.what()).find("t.yaml:3"), std::string::npos) << e.what();
  }
  const InterfaceConfig custom =
      interface_config(io::parse_yaml("interface:\n  profile: custom\n  delay: 0.1\n", "t.yaml"));
  EXPECT_EQ(custom.delay, 0.1);
  EXPECT_TRUE(custom.ripple_amplitude.isZero());
  EXPECT_THROW((void)interface_config(io::parse_yaml("interface:\n  profile: fri\n", "t.yaml")), io::InputError);
  EXPECT_THROW((void)interface_config(io::parse_yaml("interface:\n  profile: custom\n  delay: -1\n", "t.yaml")),
               io::InputError);
  EXPECT_TRUE(interface_config(io::parse_yaml("period: 0.001\n", "t.yaml")).direct());
}

namespace {
// The controller (the defaults, no candidates, nothing tared) on an ideal arm behind the iiwa_stack
// interface, pushed at `force` [N] along x; the arm stops `stop_at` [s] into the push. Returns when
// the tracking hold came [s into the push], -1 if never within `duration`.
double hold_behind_iiwa_stack(double force, double duration, double stop_at = 1e9) {
  ControllerConfig cfg;
  cfg.wrench.tare_samples = 0;
  cfg.targets.candidates.clear();
  cfg.shared.enabled = false;
  auto arm = std::make_unique<StoppableArm>();
  StoppableArm& stoppable = *arm;
  InterfacePlant plant(std::move(arm), interface_profile("iiwa_stack"), cfg.period);
  Pose start = at(Vec3(0.45, -0.2, 0.4));
  plant.reset(start);
  Controller controller(cfg);
  Input in;
  Output out;
  in.dt = cfg.period;
  in.pose_measured = plant.pose();
  for (int i = 0; i < 300; ++i) controller.update(in, out);  // the start-up check: hands off
  EXPECT_EQ(out.status, Status::Ok);
  Wrench hand;
  hand.force = Vec3(force, 0.0, 0.0);
  const int n = static_cast<int>(duration / cfg.period);
  for (int i = 0; i < n; ++i) {
    const double t = i * cfg.period;
    stoppable.stopped = t >= stop_at;
    plant.step(cfg.period, hand);
    in.pose_measured = plant.pose();
    in.wrench_sensor = plant.sensed_wrench();
    if (controller.update(in, out) == Status::TrackingError) return t;
    plant.command(out.pose_command, out.twist_command);
  }
  return -1.0;
}
}  // namespace

TEST(TrackingCheckBehindIiwaStack, PushesAtEveryForceNeverHold) {
  // The lab's measurement: a steady 60 N push (0.23 m/s) held the robot 0.27 s in with the check
  // against the last command. On the trail of the last safety.tracking_lag it never holds.
  for (double force : {20.0, 40.0, 60.0, 100.0}) EXPECT_LT(hold_behind_iiwa_stack(force, 1.8), 0.0) << force << " N";
}

TEST(TrackingCheckBehindIiwaStack, AnArmThatStopsIsHeldWithinTheStatedTime) {
  // docs/SAFETY.md: within safety.tracking_lag + tracking_error_limit / |v| of the arm stopping
  // (0.35 + 0.05 / 0.23 = 0.56 s at 60 N); behind the 0.28 s delay it comes 0.28 s sooner.
  const SafetyConfig s;
  const double v = 59.0 / 255.0;  // past the 1 N deadband, at the default D
  const double stop = 1.0;
  const double held = hold_behind_iiwa_stack(60.0, 2.5, stop) - stop;
  EXPECT_GT(held, 0.0);
  EXPECT_LT(held, s.tracking_lag + s.tracking_error_limit / v);
  EXPECT_NEAR(held, s.tracking_lag - 0.28 + s.tracking_error_limit / v, 0.03);
}
