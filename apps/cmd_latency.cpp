//! `sharc latency`: the distribution of Controller::update() times in a closed loop (ideal robot: the
//! measured pose is the command) with a varying operator force, the real-time figure behind
//! docs/PERFORMANCE.md. Each update() is timed alone with std::chrono::steady_clock (clock_gettime via
//! the vDSO); the operator model runs outside the timed interval.
#include "commands.hpp"
#include "common.hpp"

#include "sim/synthetic_force.hpp"

#include <nlohmann/json.hpp>

#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include "sharc/random.hpp"
#include <vector>

namespace sharc::cli {

namespace {

using Clock = std::chrono::steady_clock;

// A 3-25-4 tanh network with random weights: the same size, so the same cost, as the paper's classifier.
// Its decisions mean nothing; it is only used when no trained model is available.
MlpModel builtin_random_model() {
  Rng rng(7);
  MlpModel m;
  const auto layer = [&](int out, int in, Activation a) {
    DenseLayer l;
    l.weights.resize(out, in);
    l.bias.resize(out);
    const double limit = std::sqrt(6.0 / (in + out));  // Glorot-uniform
    for (int r = 0; r < out; ++r) {
      for (int c = 0; c < in; ++c) l.weights(r, c) = limit * rng.uniform(-1.0, 1.0);
      l.bias[r] = 0.1 * rng.uniform(-1.0, 1.0);
    }
    l.activation = a;
    return l;
  };
  m.layers = {layer(25, 3, Activation::Tanh), layer(4, 25, Activation::Linear)};
  m.input_mean = Vec3(5.0, 1.5, 0.03);
  m.input_std = Vec3(4.0, 1.0, 0.04);
  m.class_names = {"accompany", "opposite", "coinciding", "coinciding_deviation"};
  m.feature_names.assign(kFeatureNames.begin(), kFeatureNames.end());  // the paper's three inputs
  return m;
}

// `n` candidate targets spread over the default workspace, base frame [m].
std::vector<Vec3> spread_targets(int n) {
  std::vector<Vec3> t;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    t.emplace_back(0.5 + 0.22 * std::cos(a), 0.45 * std::sin(a), 0.3 + 0.1 * (i % 3));
  }
  return t;
}


// Nearest-rank percentile of sorted samples, p in (0, 1].
std::int64_t percentile(const std::vector<std::int64_t>& sorted, double p) {
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

// Median cost of reading the clock twice back to back: included in every sample above.
std::int64_t clock_overhead_ns() {
  std::vector<std::int64_t> d(10001);
  for (auto& v : d) {
    const auto a = Clock::now();
    const auto b = Clock::now();
    v = std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
  }
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// The reference for the tail: the same clock read back to back, with nothing in between, for
// `seconds`. Every gap above 10 us is the machine (interrupts, the hypervisor), not update(); a sample
// overlapping one is late by it, so about stalls_per_s * timed seconds samples are expected above
// 10 us whatever update() does.
std::int64_t machine_stalls(double seconds) {
  std::int64_t stalls = 0;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  for (auto last = Clock::now(); last < end;) {
    const auto now = Clock::now();
    if (now - last > std::chrono::microseconds(10)) ++stalls;
    last = now;
  }
  return stalls;
}

struct LatencyOptions {
  std::string config, model;
  int targets = 8;
  long steps = 1000000;
  long warmup = 1000;
  bool json = false;
  int rt_priority = 0;
  int cpu = -1;
};

// The model to time: the one given, the bundled one, or (neither present) builtin_random_model().
struct TimedModel {
  MlpModel model;
  std::string label;
  bool builtin = false;
};

TimedModel timed_model(const LatencyOptions& opt) {
  const std::filesystem::path model_path = or_default(opt.model, "models/default.json");
  if (!opt.model.empty() || std::filesystem::exists(model_path)) return {io::load_model(model_path).model, model_path.string(), false};
  return {builtin_random_model(), "built-in 3-25-4 random-weight model (" + model_path.string() + " not found)", true};
}

// Pins the process to --cpu and makes it a real-time thread for --rt-priority; returns what failed.
std::string apply_scheduling(const LatencyOptions& opt) {
  std::string rt_note;
  if (opt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(opt.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) rt_note += " (pinning to CPU failed: " + std::string(std::strerror(errno)) + ")";
  }
  if (opt.rt_priority > 0) {
    // What a real-time control thread does: no page faults, no preemption by ordinary processes.
    sched_param p{};
    p.sched_priority = opt.rt_priority;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) rt_note += " (mlockall failed: " + std::string(std::strerror(errno)) + ")";
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
      rt_note += " (SCHED_FIFO failed: " + std::string(std::strerror(errno)) + ")";
  }
  return rt_note;
}

// The timed cycles: their update() times, sorted [ns], how many returned Ok, and the last output.
struct Timings {
  std::vector<std::int64_t> ns;
  std::uint64_t ok = 0;
  Output out;
};

Timings time_updates(Controller& controller, const ControllerConfig& config, const LatencyOptions& opt) {
  sim::SyntheticForce op(config.targets.candidates, 1);
  Input in;
  in.dt = config.period;
  in.pose_measured.position = 0.5 * (config.safety.workspace_min + config.safety.workspace_max);
  Timings r;
  r.ns.resize(static_cast<std::size_t>(opt.steps));
  const long total = opt.warmup + opt.steps;
  for (long i = 0; i < total; ++i) {
    in.wrench_sensor.force = op(static_cast<double>(i) * config.period, in.pose_measured.position);
    const auto t0 = Clock::now();
    const Status s = controller.update(in, r.out);
    const auto t1 = Clock::now();
    in.pose_measured = r.out.pose_command;  // ideal robot
    if (i < opt.warmup) continue;
    r.ns[static_cast<std::size_t>(i - opt.warmup)] = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
    r.ok += s == Status::Ok;
  }
  return r;
}

// The figures of --json, which the table prints too, and the machine's stalls. Measures the clock's
// overhead and the stalls after the timed cycles, as references.
struct LatencyReport {
  nlohmann::json json;
  std::int64_t machine_stalls = 0;  // in as long as the timed updates took (at least 0.1 s)
};

LatencyReport latency_report(Timings& r, const LatencyOptions& opt, const TimedModel& model, const std::string& rt_note) {
  double sum = 0.0;
  std::uint64_t over_10us = 0;
  for (const auto v : r.ns) {
    sum += static_cast<double>(v);
    over_10us += v > 10000;
  }
  std::sort(r.ns.begin(), r.ns.end());
  const std::vector<std::int64_t>& ns = r.ns;
  nlohmann::json j;
  j["p50_ns"] = percentile(ns, 0.50);
  j["p90_ns"] = percentile(ns, 0.90);
  j["p99_ns"] = percentile(ns, 0.99);
  j["p999_ns"] = percentile(ns, 0.999);
  j["p9999_ns"] = percentile(ns, 0.9999);
  j["max_ns"] = ns.back();
  j["samples_over_10us"] = over_10us;
  j["timed_seconds"] = sum * 1e-9;
  j["min_ns"] = ns.front();
  j["mean_ns"] = sum / static_cast<double>(ns.size());
  j["clock_overhead_ns"] = clock_overhead_ns();
  const double reference_seconds = std::max(0.1, sum * 1e-9);
  const std::int64_t stalls = machine_stalls(reference_seconds);
  j["machine_stalls_per_s"] = static_cast<double>(stalls) / reference_seconds;
  j["machine_stalls_expected_in_samples"] = static_cast<double>(stalls) / reference_seconds * sum * 1e-9;
  j["steps"] = opt.steps;
  j["warmup_steps"] = opt.warmup;
  j["targets"] = opt.targets;
  j["ok_fraction"] = static_cast<double>(r.ok) / static_cast<double>(ns.size());
  j["targets_selected"] = r.out.counters.targets_selected;
  j["targets_reached"] = r.out.counters.targets_reached;
  j["model"] = model.label;
  j["model_builtin_random"] = model.builtin;
  j["rt_priority"] = opt.rt_priority;
  j["cpu"] = opt.cpu;
  if (!rt_note.empty()) j["rt_note"] = rt_note;
  return {j, stalls};
}

void print_latency_table(const LatencyReport& report, const LatencyOptions& opt, const ControllerConfig& config,
                         const TimedModel& model, const std::string& rt_note) {
  const nlohmann::json& j = report.json;
  const double timed_seconds = j["timed_seconds"].get<double>();
  std::cout << "sharc latency: Controller::update() with " << opt.targets << " candidate targets, " << opt.steps
            << " timed cycles at " << 1.0 / config.period << " Hz (closed loop, ideal robot, varying force)\n"
            << "model: " << model.label << "\n";
  if (model.builtin) std::cout << "       timing is representative (same size); the controller's decisions are not\n";
  if (opt.rt_priority > 0 || opt.cpu >= 0)
    std::cout << "scheduling: SCHED_FIFO priority " << opt.rt_priority << ", cpu " << opt.cpu << rt_note << "\n";
  std::cout << std::fixed << std::setprecision(0) << "  p50    " << std::setw(9) << j["p50_ns"].get<double>()
            << " ns\n  p99    " << std::setw(9) << j["p99_ns"].get<double>() << " ns\n  p99.9  " << std::setw(9)
            << j["p999_ns"].get<double>() << " ns\n  max    " << std::setw(9) << j["max_ns"].get<double>()
            << " ns\n  mean   " << std::setw(9) << j["mean_ns"].get<double>() << " ns\n"
            << "samples above 10 us: " << j["samples_over_10us"].get<std::uint64_t>() << " in " << std::setprecision(3)
            << timed_seconds << " s of timed updates; the clock alone, read back to back for as long, jumped by more than 10 us "
            << report.machine_stalls << " times (" << std::setprecision(0) << j["machine_stalls_per_s"].get<double>()
            << " per s, the machine's share of the samples above 10 us)\n"
            << "clock read overhead included in each sample: ~" << j["clock_overhead_ns"].get<double>()
            << " ns; cycles in normal operation (status ok): " << std::setprecision(1)
            << 100.0 * j["ok_fraction"].get<double>() << " %; targets selected " << j["targets_selected"].get<std::uint64_t>()
            << ", reached " << j["targets_reached"].get<std::uint64_t>() << "\n";
}

int run_latency(const LatencyOptions& opt) {
  const auto doc = io::load_yaml(or_default(opt.config, "config/default.yaml"));
  ControllerConfig config = io::controller_config(doc);
  config.targets.candidates = spread_targets(opt.targets);
  TimedModel model = timed_model(opt);
  Controller controller(config, std::move(model.model));
  const std::string rt_note = apply_scheduling(opt);
  Timings timings = time_updates(controller, config, opt);
  const LatencyReport report = latency_report(timings, opt, model, rt_note);
  if (opt.json) std::cout << report.json.dump() << "\n";
  else print_latency_table(report, opt, config, model, rt_note);
  return 0;
}

void add_latency(CLI::App& app, Run& run) {
  auto opt = std::make_shared<LatencyOptions>();
  CLI::App* cmd = app.add_subcommand("latency", "time Controller::update() in a closed loop; print p50/p99/p99.9/max");
  cmd->add_option("--config", opt->config, "YAML configuration (default: config/default.yaml)");
  cmd->add_option("--model", opt->model,
                  "classifier model JSON (default: models/default.json; if absent, a built-in random-weight "
                  "3-25-4 model of the same size)");
  cmd->add_option("--targets", opt->targets, "candidate targets (replace the configuration's)")
      ->check(in_range(0, static_cast<int>(kMaxCandidates)));
  cmd->add_option("--steps", opt->steps, "timed control cycles (1 kHz)")->check(in_range(1, 1e9));
  cmd->add_option("--warmup", opt->warmup, "untimed cycles first")->check(in_range(0, 1e9));
  cmd->add_flag("--json", opt->json, "print one JSON object instead of the table");
  cmd->add_option("--rt-priority", opt->rt_priority,
                  "run as a real-time thread would: SCHED_FIFO at this priority, memory locked (needs privileges)")
      ->check(in_range(1, 99));
  cmd->add_option("--cpu", opt->cpu, "pin the loop to this CPU")->check(in_range(0, 1023));
  cmd->callback([&run, opt] { run = [opt] { return run_latency(*opt); }; });
}

const Registrar registrar(60, add_latency);
}  // namespace

}  // namespace sharc::cli
