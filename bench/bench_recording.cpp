// sharc_node's control cycle (ros/src/control_cycle.hpp: the samples taken, update(), the snapshot)
// without (0) and with (1) the recorder's part (ros/src/recording_tap.hpp: the row built and queued),
// while the writer thread formats and writes the rows to a temporary directory, a step committed
// (fsync, rename, manifest) every 5000 cycles. 8 candidates, as BM_ControllerUpdate/8. Both arguments
// in one run give the recording's cost as a ratio (docs/PERFORMANCE.md). The cycles come far faster
// than a control rate, so the writer falls behind and rows are dropped: `rows_queued` says how many
// took the queue's full path (a drop costs less: the figure with 1 is then a lower bound).
#include "bench_config.hpp"
#include "bench_registry.hpp"

#ifdef SHARC_BENCH_HAVE_TOOLS
#include "../ros/src/control_cycle.hpp"
#include "../ros/src/recording_tap.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <unistd.h>

namespace sharc::bench {
namespace {

constexpr std::size_t kSteps = 60000;
constexpr double kPeriodS = 0.001;
constexpr std::int64_t kPeriodNs = 1'000'000;

void BM_NodeCycle(benchmark::State& state) {
  const bool recording = state.range(0) != 0;
  ControllerConfig config = default_config();
  config.targets.candidates = candidate_targets(8);
  const BenchModel model = default_model();

  // The hand's force along the trajectory, recorded once untimed (the timed loop replays it).
  static std::vector<Vec3> forces;
  if (forces.empty()) {
    Controller c(config, model.model);
    OperatorForce op(config.targets.candidates, 99);
    Input in;
    in.dt = kPeriodS;
    in.pose_measured.position = Vec3(0.5, 0.0, 0.35);
    Output out;
    for (std::size_t i = 0; i < kSteps; ++i) {
      forces.push_back(op(static_cast<double>(i) * kPeriodS, in.pose_measured.position));
      in.wrench_sensor.force = forces.back();
      c.update(in, out);
      in.pose_measured = out.pose_command;
    }
  }

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sharc_bench_rec_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::unique_ptr<io::RecordingWriter> writer;
  ros1::RecordingTap tap;
  if (recording) {
    io::RecordingInfo info;
    info.labels = {"accompany", "opposite", "coinciding", "coinciding_deviation"};
    info.rate_hz = 1.0 / kPeriodS;
    writer = std::make_unique<io::RecordingWriter>(dir, info);
    tap.set_writer(writer.get());
  }
  ros1::ControlCycle cycle(config, model.model);
  Pose pose;
  pose.position = Vec3(0.5, 0.0, 0.35);
  std::int64_t now_ns = 1'000'000'000;
  std::size_t i = 0;
  std::uint32_t seq = 0;
  int step = 0;
  const auto now = [&] { return ros1::CycleTime{now_ns, now_ns}; };
  for (auto _ : state) {
    ros1::PoseSample& p = cycle.pose_in.back();
    p.pose_base = pose;
    p.info = ros1::SampleInfo{now_ns, 0, true, {}};
    cycle.pose_in.commit();
    ros1::WrenchSample& w = cycle.wrench_in.back();
    w.wrench_sensor.force = forces[i];
    w.info = ros1::SampleInfo{now_ns, 0, true, {}};
    cycle.wrench_in.commit();
    const ros1::CycleSnapshot& snap = cycle.step(now, ros1::LoopStats{});
    if (recording) {
      if (i % 5000 == 0) tap.command({step++, 2, false, ++seq});
      tap.on_cycle(snap, cycle.controller().operator_wrench_base());
    }
    pose = snap.pose_command;
    now_ns += kPeriodNs;
    if (++i == kSteps) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  if (recording) {
    const auto queued = static_cast<double>(tap.cycles_recorded() - tap.rows_dropped());
    state.counters["rows_queued"] = queued / static_cast<double>(tap.cycles_recorded());
    tap.set_writer(nullptr);
    writer.reset();
  }
  std::filesystem::remove_all(dir);
  state.SetLabel(recording ? "recording" : "not recording");
}

}  // namespace

void register_recording() { benchmark::RegisterBenchmark("BM_NodeCycle", BM_NodeCycle)->Arg(0)->Arg(1); }

}  // namespace sharc::bench
#else
namespace sharc::bench {
void register_recording() {}
}  // namespace sharc::bench
#endif
