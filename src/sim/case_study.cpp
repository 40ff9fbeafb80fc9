#include "sim/case_study.hpp"

#include "sim/statistics.hpp"

#include "io/atomic_file.hpp"
#include "io/config_yaml.hpp"
#include "io/error.hpp"
#include "sharc/config_error.hpp"
#include "sharc/random.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <atomic>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <thread>

namespace sharc::sim {

void CaseStudyConfig::validate() const {
  validate_parameters(*this, "case_study");
  validate_parameters(faults, "case_study.faults");
  if (objects.empty() || objects.size() > 8) throw ConfigError("case_study.objects", "needs 1 to 8 positions");
  if (places.size() < objects.size() || places.size() > 8)
    throw ConfigError("case_study.places", "needs at least as many places as objects (at most 8)");
}

CaseStudyConfig case_study_config(const io::ConfigDocument& doc) {
  CaseStudyConfig c;
  const YAML::Node n = doc.root[std::string(kCaseStudySection.name)];
  io::read_section(doc, n, std::string(kCaseStudySection.name), c);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    io::fail_field(doc, io::locate(doc.root, e.field()), e.field(), e.message());
  }
  return c;
}

const std::vector<CaseStudyMode>& case_study_modes() {
  static const std::vector<CaseStudyMode> modes{
      {"passive", false, std::nullopt, "pure admittance (H-L control disabled), constant M and D", AdmittanceLaw::Constant},
      {"variable_duchaine", false, std::nullopt, "variable admittance, Duchaine & Gosselin 2007 (H-L control disabled)",
       AdmittanceLaw::Duchaine},
      {"variable_lecours", false, std::nullopt, "variable admittance, Lecours et al. 2012 (H-L control disabled)",
       AdmittanceLaw::Lecours},
      {"shared", true, std::nullopt, "the shared controller, targets.prediction as configured", std::nullopt},
      {"shared_paper", true, PredictionRule::Paper, "the shared controller, Sec. 6's prediction rule", std::nullopt},
      {"shared_belief", true, PredictionRule::Belief, "the shared controller, the target belief", std::nullopt},
  };
  return modes;
}

const CaseStudyMode& case_study_mode(std::string_view name) {
  std::string known;
  for (const CaseStudyMode& m : case_study_modes()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw std::invalid_argument("unknown case-study mode '" + std::string(name) + "' (known: " + known + ")");
}

const ModeResult* CaseStudyResult::find(std::string_view name) const noexcept {
  for (const ModeResult& m : modes)
    if (m.mode == name) return &m;
  return nullptr;
}

namespace {

// Running min/max/mean/std (Welford); merge() is Chan et al.'s pairwise update, so trials computed
// apart and merged in a fixed order give one result whatever the threads.
struct Accumulator {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  double mean = 0.0, m2 = 0.0;
  std::size_t n = 0;
  void add(double x) {
    ++n;
    min = std::min(min, x);
    max = std::max(max, x);
    const double d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d * (x - mean);
  }
  void merge(const Accumulator& o) {
    if (o.n == 0) return;
    if (n == 0) {
      *this = o;
      return;
    }
    const double na = static_cast<double>(n), nb = static_cast<double>(o.n), nab = na + nb;
    const double d = o.mean - mean;
    mean += d * nb / nab;
    m2 += o.m2 + d * d * na * nb / nab;
    n += o.n;
    min = std::min(min, o.min);
    max = std::max(max, o.max);
  }
  [[nodiscard]] Stats stats() const {
    Stats s;
    s.count = n;
    if (n == 0) return s;
    s.min = min;
    s.max = max;
    s.mean = mean;
    s.std = n > 1 ? std::sqrt(m2 / static_cast<double>(n - 1)) : 0.0;
    return s;
  }
};

// What one trial gives; ModeResult adds them up.
struct TrialResult {
  Accumulator force, fatigue;
  double path = 0.0, time = 0.0, latency_sum = 0.0, fight_time = 0.0;
  int latency_n = 0;
  ModeResult counts;  //!< the integer fields of one trial
};

// Mode/behaviour as small integers for the logs (gnuplot reads numbers).
int as_int(Mode m) { return static_cast<int>(m); }
int as_int(Behaviour b) { return static_cast<int>(b); }

// Corrupts the sensor stream as configured; deterministic per trial seed.
class FaultInjector {
 public:
  FaultInjector(const FaultConfig& config, unsigned seed) : config_(config), rng_(seed ^ 0x5eed5u) {}

  //! Applies the active faults to this step's reading; `age` is the sample age handed to the controller.
  void apply(double dt, Wrench& wrench, double& age, FaultCounts& counts) {
    if (!config_.enabled) return;
    auto starts = [&](double rate) { return rng_.uniform() < rate * dt; };
    if (dropout_left_ <= 0.0 && starts(config_.dropout_rate)) {
      dropout_left_ = config_.dropout_duration;
      held_ = wrench;
      held_age_ = 0.0;
      ++counts.dropouts;
      ++counts.injected;
    }
    if (nan_left_ <= 0 && starts(config_.nan_burst_rate)) {
      nan_left_ = config_.nan_burst_samples;
      ++counts.nan_bursts;
      ++counts.injected;
    }
    if (spike_left_ <= 0.0 && starts(config_.spike_rate)) {
      spike_left_ = config_.spike_duration;
      spike_dir_ = Vec3(rng_.normal(), rng_.normal(), rng_.normal()).normalized();
      ++counts.spikes;
      ++counts.injected;
    }
    if (drift_left_ <= 0.0 && starts(config_.drift_rate)) {
      drift_left_ = config_.drift_duration;
      drift_dir_ = Vec3(rng_.normal(), rng_.normal(), rng_.normal()).normalized();
      ++counts.drifts;
      ++counts.injected;
    }
    if (drift_left_ > 0.0) {
      drift_ += config_.drift_speed * dt * drift_dir_;
      drift_left_ -= dt;
    }
    wrench.force += drift_;
    if (spike_left_ > 0.0) {
      wrench.force += config_.spike_force * spike_dir_;
      spike_left_ -= dt;
    }
    if (dropout_left_ > 0.0) {  // the stream is frozen: the last sample, ever older
      held_age_ += dt;
      wrench = held_;
      age = held_age_;
      dropout_left_ -= dt;
    }
    if (nan_left_ > 0) {
      wrench.force.x() = std::numeric_limits<double>::quiet_NaN();
      --nan_left_;
    }
  }

 private:
  FaultConfig config_;
  Rng rng_;
  double dropout_left_ = 0.0, spike_left_ = 0.0, drift_left_ = 0.0;
  int nan_left_ = 0;
  Wrench held_{};
  double held_age_ = 0.0;
  Vec3 spike_dir_{Vec3::UnitX()}, drift_dir_{Vec3::UnitX()}, drift_{Vec3::Zero()};
};

struct TrialSpec {
  const CaseStudyMode* mode = nullptr;
  int user = 0;
  int trial = 0;
  unsigned seed = 1;
};

// The plant and operator factories may load files (MuJoCo's XML parser): one at a time.
std::mutex g_factory_mutex;

void run_trial(const CaseStudyRun& run, const TrialSpec& spec, TrialResult& acc) {
  const CaseStudyConfig& cfg = run.config;
  const double dt = run.controller.period;
  const bool shared = spec.mode->shared;
  ControllerConfig controller_config = run.controller;
  if (spec.mode->prediction) controller_config.targets.prediction = *spec.mode->prediction;
  if (spec.mode->law) controller_config.admittance.law = *spec.mode->law;
  std::unique_ptr<Plant> plant;
  std::unique_ptr<GoalOperator> op;
  {
    const std::lock_guard<std::mutex> lock(g_factory_mutex);
    plant = run.plant(spec.seed);
    op = run.make_operator(spec.user, spec.seed);
  }
  // Tool pointing down at the table for a top grasp, tool x along base -x (rotation of pi about base y):
  // with A7's +-175 deg this gives the iiwa a natural elbow-up posture over the table.
  const Pose start{cfg.start, Quat(Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()))};
  plant->reset(start);
  Controller controller(controller_config, run.model);
  controller.set_shared_enabled(shared);
  op->release(0.0);

  std::unique_ptr<io::AtomicFile> log;
  std::unique_ptr<io::AtomicFile> decisions;
  const std::string stem = spec.mode->name + "_u" + std::to_string(spec.user) +
                           "_t" + std::to_string(spec.trial);
  if (!run.out_dir.empty()) {
    log = std::make_unique<io::AtomicFile>(run.out_dir / (stem + ".csv"));
    log->stream() << "# mode: 0 idle, 1 active, 2 guiding, 3 passive, 4 hold; behaviour: 0 none, 1 accompany, "
                     "2 opposite, 3 coinciding, 4 coinciding_deviation\n"
                  << "t,x,y,z,hand_force,fatigue,hand_fx,hand_fy,hand_fz,behaviour,mode,selected,goal,action,status\n";
    decisions = std::make_unique<io::AtomicFile>(run.out_dir / (stem + "_decisions.csv"));
    decisions->stream() << "# when: 0 the operator's first push + 0.15 s, 1 the decision (passive mode: first push + 0.5 s), "
                           "2 arrival (the robot first still at the goal)\n"
                        << "action,when,candidate,x0,y0,x1,y1,behaviour,selected,goal,belief\n";
  }

  Input in;
  Output out;
  FaultInjector faults(cfg.faults, spec.seed);
  double t = 0.0;
  double fatigue = 0.0;
  const double fatigue_gain = dt / (cfg.fatigue_time_constant + dt);
  long step_index = 0;
  Vec3 last_position = plant->pose().position;
  double path = 0.0;
  int current_goal = -1, current_action = -1;
  const SafetyConfig& lim = run.controller.safety;
  Vec3 v_prev = Vec3::Zero();

  bool in_task = false;
  double action_energy = 0.0;  // into the hand during the current action [J]
  auto step = [&](bool measure) {
    const Pose pose = plant->pose();
    const Twist twist = plant->twist();
    const Wrench hand = op->hand_wrench(t, dt, pose, twist);
    plant->step(dt, hand);
    // The real port: the hand's force over the step, at the handle's mean velocity.
    action_energy -= dt * hand.force.dot(0.5 * (twist.linear + plant->twist().linear));
    in.dt = dt;
    in.pose_measured = plant->pose();
    in.wrench_sensor = plant->sensed_wrench();
    in.sample_age = 0.0;
    faults.apply(dt, in.wrench_sensor, in.sample_age, acc.counts.faults);
    controller.update(in, out);
    plant->command(out.pose_command, out.twist_command);
    t += dt;
    ++step_index;
    const double f = hand.force.norm();
    fatigue += fatigue_gain * (f - fatigue);
    const Vec3 p = plant->pose().position;
    // Safety bookkeeping on every commanded step.
    const Vec3& v = out.twist_command.linear;
    if (!(out.pose_command.position.allFinite() && v.allFinite())) ++acc.counts.nonfinite_outputs;
    if (v.norm() > lim.max_velocity * (1 + 1e-9) || (v - v_prev).norm() > lim.max_acceleration * dt * (1 + 1e-6) + 1e-12)
      ++acc.counts.limit_violations;
    for (int k = 0; k < 3; ++k)
      if (out.pose_command.position[k] < lim.workspace_min[k] - 1e-9 || out.pose_command.position[k] > lim.workspace_max[k] + 1e-9)
        ++acc.counts.limit_violations;
    v_prev = v;
    if (measure) {
      if (f > kFightForce && (out.mode == Mode::Active || out.mode == Mode::Guiding)) acc.fight_time += dt;
      acc.force.add(f);
      acc.fatigue.add(fatigue);
      path += (p - last_position).norm();
    }
    last_position = p;
    if (run.trace)
      run.trace(StepTrace{shared, spec.user, spec.trial, t, p, hand.force, out.force_base, in_task});
    if (log && step_index % cfg.log_decimation == 0) {
      log->stream() << t << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << f << ',' << fatigue << ','
                    << hand.force.x() << ',' << hand.force.y() << ',' << hand.force.z() << ','
                    << as_int(out.behaviour) << ',' << as_int(out.mode) << ',' << out.selected_target << ','
                    << current_goal << ',' << current_action << ',' << static_cast<int>(out.status) << '\n';
    }
    return hand;
  };

  // Start-up: the controller tares and checks that nobody touches the robot.
  do {
    step(false);
  } while (out.status != Status::Ok && t < 5.0);

  Rng rng(spec.seed);
  std::vector<int> objects_left(cfg.objects.size());
  for (std::size_t i = 0; i < objects_left.size(); ++i) objects_left[i] = static_cast<int>(i);
  std::vector<int> places_free(cfg.places.size());
  for (std::size_t i = 0; i < places_free.size(); ++i) places_free[i] = static_cast<int>(i);
  bool carrying = false;
  const int actions = static_cast<int>(2 * cfg.objects.size());
  const double task_start = t;
  in_task = true;
  int completed = 0;
  acc.counts.tasks_attempted += actions;
  for (int action = 0; action < actions; ++action) {
    current_action = action;
    std::vector<int>& pool = carrying ? places_free : objects_left;
    const std::vector<Vec3>& where = carrying ? cfg.places : cfg.objects;
    std::vector<Vec3> candidates;
    for (int i : pool) candidates.push_back(where[static_cast<std::size_t>(i)]);
    const int choice = static_cast<int>(rng.below(pool.size()));
    current_goal = choice;
    const Vec3 goal = candidates[static_cast<std::size_t>(choice)];
    controller.set_candidates(candidates);
    op->set_goal(t, goal, plant->pose());

    const double action_start = t;
    action_energy = 0.0;
    double first_push = -1.0, dwell = 0.0;
    int first_selection = -1;
    bool done = false;
    std::array<bool, 3> logged{};  // snapshots of the virtual trajectories taken (see below)
    double hold_time = 0.0;
    while (t - action_start < cfg.action_timeout) {
      const Wrench hand = step(true);
      // A robot that stopped in a safety hold does not follow the hand: the operator notices, lets go
      // (which releases the hold) and starts the reach again from where the robot is.
      hold_time = out.status != Status::Ok ? hold_time + dt : 0.0;
      if (hold_time >= cfg.hold_release_time) {
        op->release(t);
        for (int i = 0; i < static_cast<int>(0.5 / dt); ++i) step(true);
        op->set_goal(t, goal, plant->pose());
        hold_time = 0.0;
        continue;
      }
      // The operator let go at the goal but the robot did not stay (in shared mode it may head for
      // another target): the operator sees it and takes the handle again.
      if (op->finished()) op->set_goal(t, goal, plant->pose());
      if (first_push < 0.0 && hand.force.norm() > 1.0) first_push = t;
      if (first_selection < 0 && out.selected_target >= 0) {
        first_selection = out.selected_target;
        if (first_selection == choice && first_push >= 0.0) {
          acc.latency_sum += t - first_push;
          ++acc.latency_n;
        }
      }
      // Fig. 4: the virtual trajectories and their classes at the operator's first push, when the
      // decision is taken (in passive mode: half a second into the motion) and on arrival.
      const auto log_snapshot = [&](int when) {
        for (std::size_t c = 0; c < out.candidates.size(); ++c) {
          const auto& cs = out.candidates[c];
          decisions->stream() << action << ',' << when << ',' << c << ',' << cs.virtual_path.start.x() << ','
                              << cs.virtual_path.start.y() << ',' << cs.virtual_path.end.x() << ','
                              << cs.virtual_path.end.y() << ',' << as_int(cs.classification.behaviour) << ','
                              << (cs.selected ? 1 : 0) << ',' << (static_cast<int>(c) == choice ? 1 : 0) << ','
                              << cs.belief << '\n';
        }
        logged[static_cast<std::size_t>(when)] = true;
      };
      if (decisions) {
        if (!logged[0] && first_push >= 0.0 && t - first_push > 0.15) log_snapshot(0);
        const bool decision = shared ? out.selected_target >= 0 : (first_push >= 0.0 && t - first_push > 0.5);
        if (!logged[1] && decision) log_snapshot(1);
      }
      const Vec3 p = plant->pose().position;
      const bool still = plant->twist().linear.norm() < 0.03;
      dwell = ((p - goal).norm() < cfg.goal_tolerance && still) ? dwell + dt : 0.0;
      if (decisions && dwell > 0.0 && !logged[2]) log_snapshot(2);
      if (dwell >= cfg.dwell_time) {
        done = true;
        break;
      }
    }
    acc.counts.energy_injected_total += action_energy;
    acc.counts.energy_injected_max =
        acc.counts.energy_actions ? std::max(acc.counts.energy_injected_max, action_energy) : action_energy;
    ++acc.counts.energy_actions;
    if (shared && candidates.size() >= 2) {
      ++acc.counts.predictions;
      if (first_selection == choice) ++acc.counts.predictions_correct;
    }
    if (!done) {  // the operator gave up: the remaining actions count as not completed
      ++acc.counts.failed_actions;
      break;
    }
    ++completed;
    ++acc.counts.tasks_completed;
    pool.erase(pool.begin() + choice);
    carrying = !carrying;
    // The gripper acts; the operator lets go for a moment.
    op->release(t);
    for (int i = 0; i < static_cast<int>(cfg.pause_time / dt); ++i) step(true);
  }
  in_task = false;
  acc.path = path;
  acc.time = t - task_start;
  add_fields(acc.counts.counters, out.counters);
  ++acc.counts.trials;
  if (log) log->commit();
  if (decisions) decisions->commit();
}

// Adds the trials of one mode in (user, trial) order.
ModeResult merge_trials(const CaseStudyMode& mode, const std::vector<TrialResult>& trials, int users, int per_user) {
  ModeResult r;
  r.mode = mode.name;
  r.shared = mode.shared;
  Accumulator force, fatigue;
  double path_sum = 0.0, time_sum = 0.0, latency_sum = 0.0;
  int latency_n = 0;
  for (int user = 0; user < users; ++user) {
    Accumulator user_force;
    for (int k = 0; k < per_user; ++k) {
      const TrialResult& t = trials[static_cast<std::size_t>(user * per_user + k)];
      user_force.merge(t.force);
      fatigue.merge(t.fatigue);
      path_sum += t.path;
      time_sum += t.time;
      latency_sum += t.latency_sum;
      latency_n += t.latency_n;
      r.fight_time += t.fight_time;
      const ModeResult& c = t.counts;
      r.tasks_completed += c.tasks_completed;
      r.tasks_attempted += c.tasks_attempted;
      r.failed_actions += c.failed_actions;
      r.trials += c.trials;
      r.predictions += c.predictions;
      r.predictions_correct += c.predictions_correct;
      r.limit_violations += c.limit_violations;
      r.nonfinite_outputs += c.nonfinite_outputs;
      add_fields(r.counters, c.counters);
      if (c.energy_actions > 0)
        r.energy_injected_max = r.energy_actions ? std::max(r.energy_injected_max, c.energy_injected_max)
                                                 : c.energy_injected_max;
      r.energy_injected_total += c.energy_injected_total;
      r.energy_actions += c.energy_actions;
      r.faults.injected += c.faults.injected;
      r.faults.dropouts += c.faults.dropouts;
      r.faults.nan_bursts += c.faults.nan_bursts;
      r.faults.spikes += c.faults.spikes;
      r.faults.drifts += c.faults.drifts;
    }
    r.user_force_mean.push_back(user_force.mean);
    force.merge(user_force);
  }
  r.force = force.stats();
  r.fatigue = fatigue.stats();
  r.force_mean_ci95 = mean_ci95(r.user_force_mean);
  r.path_length = r.trials ? path_sum / r.trials : 0.0;
  r.completion_time = r.trials ? time_sum / r.trials : 0.0;
  r.prediction_latency = latency_n ? latency_sum / latency_n : 0.0;
  return r;
}

}  // namespace

CaseStudyResult run_case_study(const CaseStudyRun& run) {
  run.config.validate();
  std::vector<const CaseStudyMode*> modes;
  for (const std::string& name : run.modes) modes.push_back(&case_study_mode(name));
  if (modes.empty()) throw std::invalid_argument("the case study needs at least one mode");
  const int users = run.config.users, per_user = run.config.trials;
  const int per_mode = users * per_user;
  const int total = per_mode * static_cast<int>(modes.size());
  // Every (mode, user, trial) is a job with its own slot: the threads only decide who computes it.
  std::vector<TrialResult> results(static_cast<std::size_t>(total));
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto work = [&] {
    for (int job = next.fetch_add(1); job < total; job = next.fetch_add(1)) {
      const int m = job / per_mode, user = (job % per_mode) / per_user, trial = job % per_user;
      // The same task order and noise in every mode: the comparison differs only in the controller.
      const unsigned seed = run.config.seed * 7919u + static_cast<unsigned>(user) * 104729u +
                            static_cast<unsigned>(trial) * 1299709u;
      run_trial(run, TrialSpec{modes[static_cast<std::size_t>(m)], user, trial, seed},
                results[static_cast<std::size_t>(job)]);
      if (run.progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        run.progress(++done, total);
      }
    }
  };
  // A trace is called every step: on one thread, in job order, so its caller needs no lock.
  const int threads = run.trace ? 1
                                : std::clamp(run.threads > 0 ? run.threads
                                                             : static_cast<int>(std::thread::hardware_concurrency()),
                                             1, total);
  if (threads == 1) {
    work();
  } else {
    // A failing trial (a plant that cannot load) must not take the process down from a worker thread.
    std::exception_ptr failure;
    std::mutex failure_mutex;
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i)
      pool.emplace_back([&] {
        try {
          work();
        } catch (...) {
          const std::lock_guard<std::mutex> lock(failure_mutex);
          if (!failure) failure = std::current_exception();
          next.store(total);
        }
      });
    for (std::thread& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
  }
  CaseStudyResult r;
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const std::vector<TrialResult> slice(results.begin() + static_cast<long>(m) * per_mode,
                                         results.begin() + static_cast<long>(m + 1) * per_mode);
    r.modes.push_back(merge_trials(*modes[m], slice, users, per_user));
  }
  return r;
}

}  // namespace sharc::sim
