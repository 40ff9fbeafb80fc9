// One full Controller::update() (preprocessing with low-pass and deadband, features and classification
// against N candidate targets, shared control, admittance, limits) in a closed loop with an ideal robot.
//
// The operator's force depends on where the robot is, so it is recorded once in an untimed closed loop
// and then replayed into an identical controller, which therefore follows the same trajectory: the
// timed loop contains update() and nothing of the operator model.
#include "bench_config.hpp"
#include "bench_registry.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <optional>
#include <string>

namespace sharc::bench {
namespace {

constexpr std::size_t kRecordedSteps = 120000;  // 2 min at 1 kHz: many push/oppose/release phases
constexpr double kPeriodS = 0.001;

Pose start_pose() {
  Pose p;
  p.position = Vec3(0.5, 0.0, 0.35);
  return p;
}

std::vector<Vec3> record_forces(const ControllerConfig& config, const MlpModel& model,
                                const std::vector<Vec3>& targets) {
  Controller controller(config, model);
  OperatorForce op(targets, 99);
  Input in;
  in.dt = kPeriodS;
  in.pose_measured = start_pose();
  Output out;
  std::vector<Vec3> forces(kRecordedSteps);
  for (std::size_t i = 0; i < kRecordedSteps; ++i) {
    forces[i] = op(static_cast<double>(i) * kPeriodS, in.pose_measured.position);
    in.wrench_sensor.force = forces[i];
    controller.update(in, out);
    in.pose_measured = out.pose_command;  // ideal robot
  }
  return forces;
}

// Times update() for `config` against the force profile recorded for it (once per label).
void time_updates(benchmark::State& state, const ControllerConfig& config, const std::string& label,
                  const BenchModel& model = default_model()) {
  // Google Benchmark calls this function several times per argument; record each profile once.
  static std::map<std::string, std::vector<Vec3>> recorded;
  if (!recorded.contains(label)) recorded[label] = record_forces(config, model.model, config.targets.candidates);
  const std::vector<Vec3>& forces = recorded[label];

  Controller controller(config, model.model);
  Input in;
  in.dt = kPeriodS;
  in.pose_measured = start_pose();
  Output out;
  std::size_t i = 0, ok = 0, selected = 0;
  for (auto _ : state) {
    in.wrench_sensor.force = forces[i];
    const Status s = controller.update(in, out);
    in.pose_measured = out.pose_command;
    ok += s == Status::Ok;
    selected += out.selected_target >= 0;
    if (++i == kRecordedSteps) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  const auto n = static_cast<double>(state.iterations());
  // How much of the cycle ran the full pipeline (not a hold), and how often a target was executed.
  state.counters["ok_fraction"] = static_cast<double>(ok) / n;
  state.counters["target_fraction"] = static_cast<double>(selected) / n;
  state.counters["targets_reached"] = static_cast<double>(out.counters.targets_reached);
  state.counters["tank_depletions"] = static_cast<double>(out.counters.tank_depletions);
  state.counters["candidates"] = static_cast<double>(out.candidates.size());  // at the end of the run
  state.SetLabel(model.source);
}

// Shared control (constant admittance) with N candidates: the configured prediction rule (the target
// belief by default), or Sec. 6's rule alone: the paper's controller.
void run_controller(benchmark::State& state, std::optional<PredictionRule> rule) {
  const int n_targets = static_cast<int>(state.range(0));
  ControllerConfig config = default_config();
  config.targets.candidates = candidate_targets(n_targets);
  if (rule) config.targets.prediction = *rule;
  time_updates(state, config,
               "shared/" + std::to_string(n_targets) + "/" + std::string(to_string(config.targets.prediction)));
}
void BM_ControllerUpdate(benchmark::State& state) { run_controller(state, std::nullopt); }
void BM_ControllerUpdatePaperRule(benchmark::State& state) { run_controller(state, PredictionRule::Paper); }

// BM_ControllerUpdate with a recogniser on the rich inputs (bench_config.hpp's rich_model()): what the
// force history and the per-path projections cost against the paper's three features.
void BM_ControllerUpdateRich(benchmark::State& state) {
  const int n_targets = static_cast<int>(state.range(0));
  ControllerConfig config = default_config();
  config.targets.candidates = candidate_targets(n_targets);
  time_updates(state, config, "rich/" + std::to_string(n_targets), rich_model());
}

// The case study's baselines with 8 candidates: passive mode (H-L control off) with the admittance law
// 0 constant, 1 duchaine, 2 lecours. The candidates are still classified (the intention is reported).
void BM_ControllerLaw(benchmark::State& state) {
  const auto law = static_cast<AdmittanceLaw>(state.range(0));
  ControllerConfig config = default_config();
  config.targets.candidates = candidate_targets(8);
  config.shared.enabled = false;
  config.admittance.law = law;
  time_updates(state, config, "law/" + std::string(to_string(law)));
  state.SetLabel(std::string(to_string(law)));
}

// The shared mode with 8 candidates and the energy tank off (0) or on (1): what the tank costs.
void BM_ControllerTank(benchmark::State& state) {
  ControllerConfig config = default_config();
  config.targets.candidates = candidate_targets(8);
  config.tank.enabled = state.range(0) != 0;
  time_updates(state, config, "tank/" + std::to_string(state.range(0)));
}

// Where the candidates come from, shared mode with the 8 of BM_ControllerUpdate/8: given (0), or both (1):
// the same 8, and the learner running on every cycle (dwells detected, places recorded, the promoted ones
// added after the given, the candidates refreshed): what targets.source both costs.
void BM_ControllerSource(benchmark::State& state) {
  ControllerConfig config = default_config();
  config.targets.candidates = candidate_targets(8);
  config.targets.source = state.range(0) != 0 ? TargetSource::Both : TargetSource::Given;
  time_updates(state, config, "source/" + std::to_string(state.range(0)));
}

}  // namespace

void register_controller() {
  benchmark::RegisterBenchmark("BM_ControllerUpdate", BM_ControllerUpdate)->Arg(1)->Arg(4)->Arg(8)->Arg(16);
  benchmark::RegisterBenchmark("BM_ControllerUpdatePaperRule", BM_ControllerUpdatePaperRule)->Arg(8);
  benchmark::RegisterBenchmark("BM_ControllerUpdateRich", BM_ControllerUpdateRich)->Arg(8);
  benchmark::RegisterBenchmark("BM_ControllerLaw", BM_ControllerLaw)->Arg(0)->Arg(1)->Arg(2);
  benchmark::RegisterBenchmark("BM_ControllerTank", BM_ControllerTank)->Arg(0)->Arg(1);
  benchmark::RegisterBenchmark("BM_ControllerSource", BM_ControllerSource)->Arg(0)->Arg(1);
}

}  // namespace sharc::bench
