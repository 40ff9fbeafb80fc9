// A fixed number of Controller::update() calls on the benchmark's closed loop, for instruction counts:
//
//     valgrind --tool=callgrind --toggle-collect='sharc::bench::*timed_updates*' build/bin/sharc_update_cycles 16
//
// Google Benchmark chooses its iteration count by the clock, so its runs differ from one another;
// here every run executes the same cycles, and callgrind's count (Ir) divided by the steps is the
// instructions per update(), a figure that a loaded machine does not disturb. The digest of every
// commanded pose and selection tells two builds that behave identically apart from two that do not.
// (Valgrind runs no AVX-512: under it the kernels are the 4-wide ones.)
#include "bench_config.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace sharc::bench {
namespace {

constexpr double kPeriodS = 0.001;

Pose start_pose() {
  Pose p;
  p.position = Vec3(0.5, 0.0, 0.35);
  return p;
}

// FNV-1a over the bytes of `x`.
void mix(std::uint64_t& h, const void* x, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(x);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ULL;
}

struct Run {
  std::uint64_t digest = 0xcbf29ce484222325ULL;
  std::size_t ok = 0, selected = 0;
};

// The timed loop of BM_ControllerUpdate, once over `forces`; not inlined, so that callgrind can
// count it alone.
[[gnu::noinline]] Run timed_updates(Controller& controller, const std::vector<Vec3>& forces) {
  Input in;
  in.dt = kPeriodS;
  in.pose_measured = start_pose();
  Output out;
  Run r;
  for (const Vec3& f : forces) {
    in.wrench_sensor.force = f;
    const Status s = controller.update(in, out);
    in.pose_measured = out.pose_command;
    r.ok += s == Status::Ok;
    r.selected += out.selected_target >= 0;
    mix(r.digest, out.pose_command.position.data(), 3 * sizeof(double));
    mix(r.digest, &out.selected_target, sizeof out.selected_target);
  }
  return r;
}

int run(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s TARGETS [belief|paper] [STEPS]\n", argv[0]);
    return 2;
  }
  const int n_targets = std::atoi(argv[1]);
  const std::string rule = argc > 2 ? argv[2] : "belief";
  const long steps = argc > 3 ? std::atol(argv[3]) : 120000;
  ControllerConfig config = default_config();
  config.targets.candidates = candidate_targets(n_targets);
  if (!prediction_rule_from_string(rule, config.targets.prediction) || n_targets < 1 || steps < 1) {
    std::fprintf(stderr, "%s: TARGETS must be >= 1, the rule belief or paper, STEPS >= 1\n", argv[0]);
    return 2;
  }
  const BenchModel model = default_model();
  // The operator's force, recorded in a closed loop as BM_ControllerUpdate records it.
  std::vector<Vec3> forces(static_cast<std::size_t>(steps));
  {
    Controller controller(config, model.model);
    OperatorForce op(config.targets.candidates, 99);
    Input in;
    in.dt = kPeriodS;
    in.pose_measured = start_pose();
    Output out;
    for (std::size_t i = 0; i < forces.size(); ++i) {
      forces[i] = op(static_cast<double>(i) * kPeriodS, in.pose_measured.position);
      in.wrench_sensor.force = forces[i];
      controller.update(in, out);
      in.pose_measured = out.pose_command;
    }
  }
  Controller controller(config, model.model);
  const Run r = timed_updates(controller, forces);
  std::printf("targets %d, rule %s, %ld steps: ok %zu, selected %zu, digest %016llx (%s)\n", n_targets, rule.c_str(),
              steps, r.ok, r.selected, static_cast<unsigned long long>(r.digest), model.source.c_str());
  return 0;
}

}  // namespace
}  // namespace sharc::bench

int main(int argc, char** argv) { return sharc::bench::run(argc, argv); }
