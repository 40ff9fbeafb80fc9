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
#include <sstream>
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
      acc.counts.mode_changes.observe(out);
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
  acc.counts.safe_stops += out.counters.protective_stops + out.counters.stale_events;
  acc.counts.tracking_holds += out.counters.tracking_holds;
  acc.counts.target_switches += out.counters.target_switches;
  acc.counts.decision_restarts += out.counters.decision_restarts;
  acc.counts.overrides += out.counters.overrides;
  acc.counts.tank_depletions += out.counters.tank_depletions;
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
      r.target_switches += c.target_switches;
      r.decision_restarts += c.decision_restarts;
      r.overrides += c.overrides;
      r.limit_violations += c.limit_violations;
      r.nonfinite_outputs += c.nonfinite_outputs;
      r.safe_stops += c.safe_stops;
      r.tracking_holds += c.tracking_holds;
      if (c.energy_actions > 0)
        r.energy_injected_max = r.energy_actions ? std::max(r.energy_injected_max, c.energy_injected_max)
                                                 : c.energy_injected_max;
      r.energy_injected_total += c.energy_injected_total;
      r.energy_actions += c.energy_actions;
      r.tank_depletions += c.tank_depletions;
      r.mode_changes.merge(c.mode_changes);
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
  r.task_time = time_sum;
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

namespace {
// The first shared mode and passive, the pair Table 3 and force_mean_p compare (either may be absent).
std::pair<const ModeResult*, const ModeResult*> shared_and_passive(const CaseStudyResult& r) {
  const ModeResult* shared = nullptr;
  for (const ModeResult& m : r.modes)
    if (m.shared && !shared) shared = &m;
  return {shared, r.find("passive")};
}

double prediction_accuracy(const ModeResult& m) {
  return m.predictions ? static_cast<double>(m.predictions_correct) / m.predictions : 0.0;
}

double energy_per_action(const ModeResult& m) {
  return m.energy_actions ? m.energy_injected_total / m.energy_actions : 0.0;
}
}  // namespace

double mode_changes_per_minute(const ModeResult& m, ModeChangeCause cause) {
  return m.task_time > 0.0 ? 60.0 * static_cast<double>(m.mode_changes.count(cause)) / m.task_time : 0.0;
}

double mode_changes_per_minute(const ModeResult& m) {
  return m.task_time > 0.0 ? 60.0 * static_cast<double>(m.mode_changes.total()) / m.task_time : 0.0;
}

std::string format_table(const CaseStudyResult& r) {
  char buf[256];
  std::ostringstream o;
  const auto [shared, passive] = shared_and_passive(r);
  if (shared && passive) {
    o << "Table 3 (simulated): operator effort, " << shared->mode << " (S) vs passive (P)\n";
    o << "                     min       max      mean       std\n";
    auto row = [&](const char* name, const Stats& s) {
      std::snprintf(buf, sizeof buf, "%-14s %9.2f %9.2f %9.2f %9.2f\n", name, s.min, s.max, s.mean, s.std);
      o << buf;
    };
    row("Fatigue (S)", shared->fatigue);
    row("Fatigue (P)", passive->fatigue);
    row("Force (S) [N]", shared->force);
    row("Force (P) [N]", passive->force);
    o << "\n";
  }
  // One column per mode; the change against passive where there is one.
  int width = 15;  // wide enough for the longest mode name and a space
  for (const ModeResult& m : r.modes) width = std::max(width, static_cast<int>(m.mode.size()) + 2);
  auto header = [&] {
    std::snprintf(buf, sizeof buf, "%-26s", "");
    o << buf;
    for (const ModeResult& m : r.modes) {
      std::snprintf(buf, sizeof buf, "%*s", width, m.mode.c_str());
      o << buf;
    }
    o << "\n";
  };
  auto line = [&](const char* name, auto cell) {
    std::snprintf(buf, sizeof buf, "%-26s", name);
    o << buf;
    for (const ModeResult& m : r.modes) {
      const std::string c = cell(m);
      std::snprintf(buf, sizeof buf, "%*s", width, c.c_str());
      o << buf;
    }
    o << "\n";
  };
  auto number = [&](double v, const char* unit_format, double reference, bool is_reference) {
    char cell[64];
    if (passive && !is_reference && reference != 0.0)
      std::snprintf(cell, sizeof cell, unit_format, v, 100.0 * (v - reference) / reference);
    else
      std::snprintf(cell, sizeof cell, "%.2f", v);
    return std::string(cell);
  };
  header();
  const char* pct = "%.2f (%+.0f%%)";
  line("mean force [N]", [&](const ModeResult& m) {
    return number(m.force.mean, pct, passive ? passive->force.mean : 0.0, &m == passive);
  });
  line("  95 % CI over users [N]", [&](const ModeResult& m) {
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.2f-%.2f", m.force_mean_ci95[0], m.force_mean_ci95[1]);
    return std::string(cell);
  });
  line("max force [N]", [&](const ModeResult& m) { return number(m.force.max, "%.2f", 0.0, true); });
  line("mean fatigue proxy [N]", [&](const ModeResult& m) {
    return number(m.fatigue.mean, pct, passive ? passive->fatigue.mean : 0.0, &m == passive);
  });
  line("path length [m]", [&](const ModeResult& m) {
    return number(m.path_length, pct, passive ? passive->path_length : 0.0, &m == passive);
  });
  line("completion time [s]", [&](const ModeResult& m) {
    return number(m.completion_time, pct, passive ? passive->completion_time : 0.0, &m == passive);
  });
  line("tasks completed", [&](const ModeResult& m) {
    return std::to_string(m.tasks_completed) + "/" + std::to_string(m.tasks_attempted);
  });
  line("failed actions", [&](const ModeResult& m) { return std::to_string(m.failed_actions); });
  line("fight time [s] (>20 N)", [&](const ModeResult& m) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "%.1f", m.fight_time);
    return std::string(cell);
  });
  line("target prediction", [&](const ModeResult& m) {
    if (!m.shared) return std::string("-");
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.1f %% (%d)", 100.0 * prediction_accuracy(m), m.predictions);
    return std::string(cell);
  });
  line("  mean latency [s]", [&](const ModeResult& m) {
    if (!m.shared) return std::string("-");
    char cell[32];
    std::snprintf(cell, sizeof cell, "%.2f", m.prediction_latency);
    return std::string(cell);
  });
  line("safety holds", [&](const ModeResult& m) {
    return std::to_string(m.safe_stops + m.tracking_holds);
  });
  line("energy into hand [J/act]", [&](const ModeResult& m) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "%.3f", energy_per_action(m));
    return std::string(cell);
  });
  line("  max over actions [J]", [&](const ModeResult& m) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "%.3f", m.energy_injected_max);
    return std::string(cell);
  });
  line("tank depletions", [&](const ModeResult& m) { return std::to_string(m.tank_depletions); });
  line("mode changes [1/min]", [&](const ModeResult& m) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "%.1f", mode_changes_per_minute(m));
    return std::string(cell);
  });
  for (std::size_t k = 0; k < kModeChangeCauses; ++k) {
    const auto cause = static_cast<ModeChangeCause>(k);
    const std::string name = "  " + std::string(to_string(cause));
    line(name.c_str(), [&](const ModeResult& m) {
      char cell[32];
      std::snprintf(cell, sizeof cell, "%.1f", mode_changes_per_minute(m, cause));
      return std::string(cell);
    });
  }
  if (shared && passive) {
    std::snprintf(buf, sizeof buf,
                  "mean force per user, %s vs passive: paired Wilcoxon signed-rank p = %.3g (%zu users)\n",
                  shared->mode.c_str(), wilcoxon_signed_rank_p(shared->user_force_mean, passive->user_force_mean),
                  shared->user_force_mean.size());
    o << buf;
  }
  return o.str();
}

nlohmann::json summary_json(const CaseStudyResult& r) {
  auto mode = [](const ModeResult& m) {
    nlohmann::json j;
    j["force_mean"] = m.force.mean;
    j["force_mean_ci95"] = {m.force_mean_ci95[0], m.force_mean_ci95[1]};
    j["force_max"] = m.force.max;
    j["force_min"] = m.force.min;
    j["force_std"] = m.force.std;
    j["fatigue_mean"] = m.fatigue.mean;
    j["fatigue_max"] = m.fatigue.max;
    j["fatigue_min"] = m.fatigue.min;
    j["fatigue_std"] = m.fatigue.std;
    j["path_length"] = m.path_length;
    j["completion_time"] = m.completion_time;
    j["tasks_completed"] = m.tasks_completed;
    j["tasks_attempted"] = m.tasks_attempted;
    j["failed_actions"] = m.failed_actions;
    j["fight_time"] = m.fight_time;
    j["trials"] = m.trials;
    j["user_force_mean"] = m.user_force_mean;
    j["limit_violations"] = m.limit_violations;
    j["nonfinite_outputs"] = m.nonfinite_outputs;
    j["safe_stops"] = m.safe_stops;
    j["tracking_holds"] = m.tracking_holds;
    j["energy_injected"] = {{"total", m.energy_injected_total},
                            {"per_action", energy_per_action(m)},
                            {"max", m.energy_injected_max},
                            {"actions", m.energy_actions}};
    j["tank_depletions"] = m.tank_depletions;
    nlohmann::json changes = {{"total", mode_changes_per_minute(m)}};
    for (std::size_t k = 0; k < kModeChangeCauses; ++k) {
      const auto cause = static_cast<ModeChangeCause>(k);
      changes[std::string(to_string(cause))] = mode_changes_per_minute(m, cause);
    }
    j["mode_changes_per_minute"] = changes;
    j["faults"] = {{"injected", m.faults.injected},
                   {"dropouts", m.faults.dropouts},
                   {"nan_bursts", m.faults.nan_bursts},
                   {"spikes", m.faults.spikes},
                   {"drifts", m.faults.drifts},
                   {"limit_violations", m.limit_violations},
                   {"nonfinite_outputs", m.nonfinite_outputs},
                   {"safe_stops", m.safe_stops},
                   {"tasks_completed", m.tasks_completed}};
    if (m.shared) {
      j["target_prediction_accuracy"] = prediction_accuracy(m);
      j["target_predictions"] = m.predictions;
      j["target_prediction_latency"] = m.prediction_latency;
      j["target_switches"] = m.target_switches;
      j["decision_restarts"] = m.decision_restarts;
      j["overrides"] = m.overrides;
    }
    return j;
  };
  nlohmann::json j;
  std::uint64_t injected = 0;
  for (const ModeResult& m : r.modes) {
    j[m.mode] = mode(m);
    injected += m.faults.injected;
  }
  if (injected > 0) {
    nlohmann::json f = {{"injected", 0}, {"limit_violations", 0}, {"nonfinite_outputs", 0}, {"safe_stops", 0},
                        {"tasks_completed", 0}, {"tasks_attempted", 0}};
    for (const ModeResult& m : r.modes) {
      f["injected"] = f["injected"].get<std::uint64_t>() + m.faults.injected;
      f["limit_violations"] = f["limit_violations"].get<std::uint64_t>() + m.limit_violations;
      f["nonfinite_outputs"] = f["nonfinite_outputs"].get<std::uint64_t>() + m.nonfinite_outputs;
      f["safe_stops"] = f["safe_stops"].get<std::uint64_t>() + m.safe_stops;
      f["tasks_completed"] = f["tasks_completed"].get<int>() + m.tasks_completed;
      f["tasks_attempted"] = f["tasks_attempted"].get<int>() + m.tasks_attempted;
    }
    j["faults"] = f;
  }
  const auto [shared, passive] = shared_and_passive(r);
  if (shared && passive) {
    j["force_mean_p"] = wilcoxon_signed_rank_p(shared->user_force_mean, passive->user_force_mean);
    j["force_mean_p_modes"] = {shared->mode, "passive"};
  }
  return j;
}

}  // namespace sharc::sim
