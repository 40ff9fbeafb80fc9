// The whole simulated co-manipulation loop at 1 kHz: MuJoCo iiwa 14 (IK, joint servo, physics, F/T
// sensor model) + the case study's simulated operator + the controller with its trained model. One
// iteration is one control period; sim_seconds_per_wall_second is the real-time factor.
#include "bench_config.hpp"
#include "bench_registry.hpp"

// The simulator is part of the tool layers (SHARC_BUILD_TOOLS); a core-only build has no closed loop.
#ifdef SHARC_BENCH_HAVE_TOOLS
#include "sim/case_study.hpp"
#include "sim/case_study_operator.hpp"
#include "sim/mujoco_plant.hpp"
#endif

#include <benchmark/benchmark.h>

#include <ctime>
#include <memory>
#include <numbers>

namespace sharc::bench {

#ifdef SHARC_BENCH_HAVE_TOOLS
namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_MujocoClosedLoop(benchmark::State& state) {
  const sim::CaseStudyConfig task;  // its workspace: start pose, objects and places
  std::vector<Vec3> candidates = task.objects;
  candidates.insert(candidates.end(), task.places.begin(), task.places.end());
  ControllerConfig config = default_config();
  config.targets.candidates = candidates;
  const BenchModel model = default_model();
  const double dt_s = config.period;

  sim::MujocoIiwaConfig plant_config;
  plant_config.sensor.seed = 3;
  sim::MujocoIiwaPlant plant(plant_config);
  const Pose start{task.start, Quat(Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()))};
  plant.reset(start);
  Controller controller(config, model.model);
  // The case study's simulated operator (its first held-out user), through the same factory.
  const std::unique_ptr<sim::GoalOperator> op = sim::case_study_operators(task)(0, 11);
  op->release(0.0);

  Rng rng(5);
  Input in;
  Output out;
  double t_s = 0.0;
  double next_goal_s = 1.0;  // hands off first: the controller tares
  std::size_t goal = 0;
  bool reaching = false;
  std::int64_t reached = 0, ok = 0;
  const double cpu0_s = cpu_seconds();
  for (auto _ : state) {
    const Pose pose = plant.pose();
    if (t_s >= next_goal_s) {
      goal = static_cast<std::size_t>(rng.below(candidates.size()));
      op->set_goal(t_s, candidates[goal], pose);
      reaching = true;
      next_goal_s = t_s + 8.0;  // give up on a goal after 8 s
    } else if (reaching && (pose.position - candidates[goal]).norm() < task.goal_tolerance) {
      ++reached;
      reaching = false;
      op->release(t_s);
      next_goal_s = t_s + task.pause_time;
    }
    const Wrench hand = op->hand_wrench(t_s, dt_s, pose, plant.twist());
    plant.step(dt_s, hand);
    in.dt = dt_s;
    in.pose_measured = plant.pose();
    in.wrench_sensor = plant.sensed_wrench();
    ok += controller.update(in, out) == Status::Ok;
    plant.command(out.pose_command, out.twist_command);
    t_s += dt_s;
  }
  const double cpu_s = cpu_seconds() - cpu0_s;
  // Simulated time over elapsed wall time (UseRealTime below); over CPU time, which a loaded machine
  // disturbs less.
  state.counters["sim_seconds_per_wall_second"] = benchmark::Counter(t_s, benchmark::Counter::kIsRate);
  state.counters["sim_seconds_per_cpu_second"] = cpu_s > 0.0 ? t_s / cpu_s : 0.0;
  state.counters["goals_reached"] = static_cast<double>(reached);
  state.counters["ok_fraction"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
  state.counters["physics_steps_per_period"] = std::round(dt_s / plant.timestep());
  state.SetLabel(model.source);
}

}  // namespace
#endif

void register_closed_loop() {
#ifdef SHARC_BENCH_HAVE_TOOLS
  // 20 s of simulated time per run: several reaches, each a mix of modes.
  benchmark::RegisterBenchmark("BM_MujocoClosedLoop", BM_MujocoClosedLoop)->Iterations(20000)->UseRealTime();
#endif
}

}  // namespace sharc::bench
