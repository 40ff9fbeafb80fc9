#include "sim/case_study.hpp"

#include "sim/case_study_operator.hpp"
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
#include <optional>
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
  double assisted_time = 0.0, assisted_light_time = 0.0, light_time = 0.0, measured_time = 0.0;
  int latency_n = 0;
  ModeResult counts;  //!< the integer fields of one trial
  std::vector<Vec3> learned;  //!< --targets learned, a user's last trial: the candidates at its end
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

// The controller of one trial: the run's configuration with the mode's prediction rule and law.
ControllerConfig trial_controller_config(const CaseStudyRun& run, const TrialSpec& spec) {
  ControllerConfig c = run.controller;
  if (spec.mode->prediction) c.targets.prediction = *spec.mode->prediction;
  if (spec.mode->law) c.admittance.law = *spec.mode->law;
  return c;
}

// What one action is after: its goal among the candidates, and what the loop saw on the way.
struct ActionProgress {
  int action = 0;
  int choice = 0;  //!< the goal's index among the candidates
  Vec3 goal{Vec3::Zero()};
  double start = 0.0;
  double first_push = -1.0, dwell = 0.0, hold_time = 0.0;
  int first_selection = -1;
  bool first_correct = false;  //!< the first selection was the goal
  std::size_t offered = 0;     //!< candidates the controller chose among
  std::array<bool, 3> logged{};  //!< snapshots of the virtual trajectories taken (see log_snapshot)
};

// One trial: the plant, the operator and the controller in closed loop through the task, and what
// it measures into a TrialResult. `store`: the user's learned places (--targets learned), kept from
// trial to trial; else null.
class Trial {
 public:
  Trial(const CaseStudyRun& run, const TrialSpec& spec, TrialResult& acc, LearnedTargetStore* store)
      : run_(run), spec_(spec), cfg_(run.config), acc_(acc), store_(store), dt_(run.controller.period),
        shared_(spec.mode->shared), fatigue_gain_(dt_ / (cfg_.fatigue_time_constant + dt_)),
        faults_(cfg_.faults, spec.seed) {
    {
      const std::lock_guard<std::mutex> lock(g_factory_mutex);
      plant_ = run.plant(spec.seed);
      op_ = run.make_operator(spec.user, spec.seed);
    }
    // Tool pointing down at the table for a top grasp, tool x along base -x (rotation of pi about base y):
    // with A7's +-175 deg this gives the iiwa a natural elbow-up posture over the table.
    const Pose start{cfg_.start, Quat(Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()))};
    plant_->reset(start);
    ControllerConfig controller_config = trial_controller_config(run, spec);
    if (store_) controller_config.targets.source = TargetSource::Learned;
    controller_.emplace(controller_config, run.model);
    if (store_) controller_->attach_target_store(store_);
    controller_->set_shared_enabled(shared_);
    all_targets_ = cfg_.objects;  // --targets all
    all_targets_.insert(all_targets_.end(), cfg_.places.begin(), cfg_.places.end());
    op_->release(0.0);
    open_logs();
    last_position_ = plant_->pose().position;
  }

  void run() {
    start_up();
    run_task();
    finish();
  }

 private:
  void open_logs() {
    if (run_.out_dir.empty()) return;
    const std::string stem = spec_.mode->name + "_u" + std::to_string(spec_.user) +
                             "_t" + std::to_string(spec_.trial);
    log_ = std::make_unique<io::AtomicFile>(run_.out_dir / (stem + ".csv"));
    log_->stream() << "# mode: 0 idle, 1 active, 2 guiding, 3 passive, 4 hold; behaviour: 0 none, 1 accompany, "
                      "2 opposite, 3 coinciding, 4 coinciding_deviation\n"
                   << "t,x,y,z,hand_force,fatigue,hand_fx,hand_fy,hand_fz,behaviour,mode,selected,goal,action,status\n";
    decisions_ = std::make_unique<io::AtomicFile>(run_.out_dir / (stem + "_decisions.csv"));
    decisions_->stream() << "# when: 0 the operator's first push + 0.15 s, 1 the decision (passive mode: first push + 0.5 s), "
                            "2 arrival (the robot first still at the goal)\n"
                         << "action,when,candidate,x0,y0,x1,y1,behaviour,selected,goal,belief\n";
  }

  // One control cycle: the hand pushes, the plant moves, the controller reads and commands.
  Wrench step(bool measure) {
    const Pose pose = plant_->pose();
    const Twist twist = plant_->twist();
    const Wrench hand = op_->hand_wrench(t_, dt_, pose, twist);
    plant_->step(dt_, hand);
    // The real port: the hand's force over the step, at the handle's mean velocity.
    action_energy_ -= dt_ * hand.force.dot(0.5 * (twist.linear + plant_->twist().linear));
    in_.dt = dt_;
    in_.pose_measured = plant_->pose();
    in_.wrench_sensor = plant_->sensed_wrench();
    in_.sample_age = 0.0;
    faults_.apply(dt_, in_.wrench_sensor, in_.sample_age, acc_.counts.faults);
    controller_->update(in_, out_);
    plant_->command(out_.pose_command, out_.twist_command);
    t_ += dt_;
    ++step_index_;
    const double f = hand.force.norm();
    fatigue_ += fatigue_gain_ * (f - fatigue_);
    const Vec3 p = plant_->pose().position;
    check_envelope();
    if (measure) {
      acc_.counts.mode_changes.observe(out_);
      const bool assisting = out_.mode == Mode::Active || out_.mode == Mode::Guiding;
      if (f > kFightForce && assisting) acc_.fight_time += dt_;
      acc_.measured_time += dt_;
      if (f < kLightForce) acc_.light_time += dt_;
      if (assisting) acc_.assisted_time += dt_;
      if (assisting && f < kLightForce) acc_.assisted_light_time += dt_;
      acc_.force.add(f);
      acc_.fatigue.add(fatigue_);
      path_ += (p - last_position_).norm();
    }
    last_position_ = p;
    if (run_.trace)
      run_.trace(StepTrace{shared_, spec_.user, spec_.trial, t_, p, hand.force, out_.force_base, in_task_});
    if (log_ && step_index_ % cfg_.log_decimation == 0) log_step(p, f, hand);
    return hand;
  }

  // Safety bookkeeping on every commanded step.
  void check_envelope() {
    const SafetyConfig& lim = run_.controller.safety;
    const Vec3& v = out_.twist_command.linear;
    if (!(out_.pose_command.position.allFinite() && v.allFinite())) ++acc_.counts.nonfinite_outputs;
    if (v.norm() > lim.max_velocity * (1 + 1e-9) || (v - v_prev_).norm() > lim.max_acceleration * dt_ * (1 + 1e-6) + 1e-12)
      ++acc_.counts.limit_violations;
    for (int k = 0; k < 3; ++k)
      if (out_.pose_command.position[k] < lim.workspace_min[k] - 1e-9 || out_.pose_command.position[k] > lim.workspace_max[k] + 1e-9)
        ++acc_.counts.limit_violations;
    v_prev_ = v;
  }

  void log_step(const Vec3& p, double f, const Wrench& hand) {
    log_->stream() << t_ << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << f << ',' << fatigue_ << ','
                   << hand.force.x() << ',' << hand.force.y() << ',' << hand.force.z() << ','
                   << as_int(out_.behaviour) << ',' << as_int(out_.mode) << ',' << out_.selected_target << ','
                   << current_goal_ << ',' << current_action_ << ',' << static_cast<int>(out_.status) << '\n';
  }

  // Start-up: the controller tares and checks that nobody touches the robot.
  void start_up() {
    do {
      step(false);
    } while (out_.status != Status::Ok && t_ < 5.0);
  }

  // The pick-and-place task: objects to places in a random order, each reach an action.
  void run_task() {
    Rng rng(spec_.seed);
    std::vector<int> objects_left(cfg_.objects.size());
    for (std::size_t i = 0; i < objects_left.size(); ++i) objects_left[i] = static_cast<int>(i);
    std::vector<int> places_free(cfg_.places.size());
    for (std::size_t i = 0; i < places_free.size(); ++i) places_free[i] = static_cast<int>(i);
    bool carrying = false;
    const int actions = static_cast<int>(2 * cfg_.objects.size());
    task_start_ = t_;
    in_task_ = true;
    acc_.counts.tasks_attempted += actions;
    for (int action = 0; action < actions; ++action) {
      current_action_ = action;
      std::vector<int>& pool = carrying ? places_free : objects_left;
      const std::vector<Vec3>& where = carrying ? cfg_.places : cfg_.objects;
      std::vector<Vec3> candidates;
      for (int i : pool) candidates.push_back(where[static_cast<std::size_t>(i)]);
      ActionProgress a;
      a.action = action;
      a.choice = static_cast<int>(rng.below(pool.size()));
      current_goal_ = a.choice;
      a.goal = candidates[static_cast<std::size_t>(a.choice)];
      // Given: the task-aware set. All: every target. Learned: the controller's own, refreshed at dwells.
      if (run_.targets == CaseStudyTargets::Given) controller_->set_candidates(candidates);
      if (run_.targets == CaseStudyTargets::All) controller_->set_candidates(all_targets_);
      a.offered = run_.targets == CaseStudyTargets::Given ? candidates.size() : out_.candidates.size();
      op_->set_goal(t_, a.goal, plant_->pose());
      const bool done = reach(a);
      count_action(a);
      if (!done) {  // the operator gave up: the remaining actions count as not completed
        ++acc_.counts.failed_actions;
        break;
      }
      ++acc_.counts.tasks_completed;
      pool.erase(pool.begin() + a.choice);
      carrying = !carrying;
      // The gripper acts; the operator lets go for a moment.
      op_->release(t_);
      for (int i = 0; i < static_cast<int>(cfg_.pause_time / dt_); ++i) step(true);
    }
    in_task_ = false;
  }

  // One action: steps until the robot dwells at the goal (true) or the operator's patience runs out.
  bool reach(ActionProgress& a) {
    a.start = t_;
    action_energy_ = 0.0;
    while (t_ - a.start < cfg_.action_timeout) {
      const Wrench hand = step(true);
      if (restart_after_hold(a)) continue;
      // The operator let go at the goal but the robot did not stay (in shared mode it may head for
      // another target): the operator sees it and takes the handle again.
      if (op_->finished()) op_->set_goal(t_, a.goal, plant_->pose());
      note_push_and_selection(a, hand);
      if (decisions_) {
        if (!a.logged[0] && a.first_push >= 0.0 && t_ - a.first_push > 0.15) log_snapshot(a, 0);
        const bool decision = shared_ ? out_.selected_target >= 0 : (a.first_push >= 0.0 && t_ - a.first_push > 0.5);
        if (!a.logged[1] && decision) log_snapshot(a, 1);
      }
      if (arrived(a)) return true;
    }
    return false;
  }

  // A robot that stopped in a safety hold does not follow the hand: the operator notices, lets go
  // (which releases the hold) and starts the reach again from where the robot is.
  bool restart_after_hold(ActionProgress& a) {
    a.hold_time = out_.status != Status::Ok ? a.hold_time + dt_ : 0.0;
    if (a.hold_time < cfg_.hold_release_time) return false;
    op_->release(t_);
    for (int i = 0; i < static_cast<int>(0.5 / dt_); ++i) step(true);
    op_->set_goal(t_, a.goal, plant_->pose());
    a.hold_time = 0.0;
    return true;
  }

  void note_push_and_selection(ActionProgress& a, const Wrench& hand) {
    if (a.first_push < 0.0 && hand.force.norm() > 1.0) a.first_push = t_;
    if (a.first_selection < 0 && out_.selected_target >= 0) {
      a.first_selection = out_.selected_target;
      a.first_correct = is_goal(a, a.first_selection);
      if (a.first_correct && a.first_push >= 0.0) {
        acc_.latency_sum += t_ - a.first_push;
        ++acc_.latency_n;
      }
    }
  }

  // The robot still within the goal tolerance for the dwell time.
  bool arrived(ActionProgress& a) {
    const Vec3 p = plant_->pose().position;
    const bool still = plant_->twist().linear.norm() < 0.03;
    a.dwell = ((p - a.goal).norm() < cfg_.goal_tolerance && still) ? a.dwell + dt_ : 0.0;
    if (decisions_ && a.dwell > 0.0 && !a.logged[2]) log_snapshot(a, 2);
    return a.dwell >= cfg_.dwell_time;
  }

  // Fig. 4: the virtual trajectories and their classes at the operator's first push, when the
  // decision is taken (in passive mode: half a second into the motion) and on arrival.
  void log_snapshot(ActionProgress& a, int when) {
    for (std::size_t c = 0; c < out_.candidates.size(); ++c) {
      const auto& cs = out_.candidates[c];
      decisions_->stream() << a.action << ',' << when << ',' << c << ',' << cs.virtual_path.start.x() << ','
                           << cs.virtual_path.start.y() << ',' << cs.virtual_path.end.x() << ','
                           << cs.virtual_path.end.y() << ',' << as_int(cs.classification.behaviour) << ','
                           << (cs.selected ? 1 : 0) << ',' << (static_cast<int>(c) == a.choice ? 1 : 0) << ','
                           << cs.belief << '\n';
    }
    a.logged[static_cast<std::size_t>(when)] = true;
  }

  // A selection is right when it is the goal: by index into the given set, else by position.
  bool is_goal(const ActionProgress& a, int selected) const {
    if (run_.targets == CaseStudyTargets::Given) return selected == a.choice;
    return selected >= 0 && static_cast<std::size_t>(selected) < out_.candidates.size() &&
           (out_.candidates[static_cast<std::size_t>(selected)].position - a.goal).norm() < cfg_.goal_tolerance;
  }

  void count_action(const ActionProgress& a) {
    acc_.counts.energy_injected_total += action_energy_;
    acc_.counts.energy_injected_max =
        acc_.counts.energy_actions ? std::max(acc_.counts.energy_injected_max, action_energy_) : action_energy_;
    ++acc_.counts.energy_actions;
    if (shared_ && a.offered >= 2) {
      ++acc_.counts.predictions;
      if (a.first_correct) ++acc_.counts.predictions_correct;
    }
  }

  void finish() {
    acc_.path = path_;
    acc_.time = t_ - task_start_;
    add_fields(acc_.counts.counters, out_.counters);
    ++acc_.counts.trials;
    if (store_) {
      acc_.learned.resize(kMaxCandidates);
      acc_.learned.resize(store_->candidates(acc_.learned));
    }
    if (log_) log_->commit();
    if (decisions_) decisions_->commit();
  }

  const CaseStudyRun& run_;
  const TrialSpec& spec_;
  const CaseStudyConfig& cfg_;
  TrialResult& acc_;
  LearnedTargetStore* store_;
  std::vector<Vec3> all_targets_;  //!< every object and place
  const double dt_;
  const bool shared_;
  const double fatigue_gain_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<GoalOperator> op_;
  std::optional<Controller> controller_;
  FaultInjector faults_;
  std::unique_ptr<io::AtomicFile> log_, decisions_;
  Input in_;
  Output out_;
  double t_ = 0.0, fatigue_ = 0.0, path_ = 0.0, action_energy_ = 0.0, task_start_ = 0.0;
  long step_index_ = 0;
  Vec3 last_position_{Vec3::Zero()}, v_prev_{Vec3::Zero()};
  int current_goal_ = -1, current_action_ = -1;
  bool in_task_ = false;  //!< between the first action's cue and the last action's end
};

void run_trial(const CaseStudyRun& run, const TrialSpec& spec, TrialResult& acc, LearnedTargetStore* store) {
  Trial(run, spec, acc, store).run();
}

// p-th percentile (linear between ranks) of `v`; 0 for none.
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(rank);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// --targets all or learned: the force by trial index and, learned, what each user's session learned.
void merge_learning(const CaseStudyConfig& cfg, CaseStudyTargets targets, const std::vector<TrialResult>& trials,
                    int users, int per_user, ModeResult& r) {
  if (targets == CaseStudyTargets::Given) return;
  for (int k = 0; k < per_user; ++k) {
    Accumulator f;
    for (int user = 0; user < users; ++user) f.merge(trials[static_cast<std::size_t>(user * per_user + k)].force);
    r.force_mean_by_trial.push_back(f.mean);
  }
  if (targets != CaseStudyTargets::Learned) return;
  r.learned = true;
  std::vector<Vec3> truth(cfg.objects);
  truth.insert(truth.end(), cfg.places.begin(), cfg.places.end());
  const auto horizontal = [](const Vec3& a, const Vec3& b) { return (a - b).head<2>().norm(); };
  constexpr double kFalse = 0.05;  // [m]
  std::vector<double> worst_error;
  double count = 0.0;
  for (int user = 0; user < users; ++user) {
    const std::vector<Vec3>& learned = trials[static_cast<std::size_t>(user * per_user + per_user - 1)].learned;
    count += static_cast<double>(learned.size());
    double worst = 0.0;
    for (const Vec3& target : truth) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const Vec3& c : learned) nearest = std::min(nearest, horizontal(target, c));
      worst = std::max(worst, nearest);
    }
    // No candidate near a target: its error is the workcell's size, not infinity (JSON has none).
    worst_error.push_back(std::isfinite(worst) ? worst : 1.0);
    for (const Vec3& c : learned) {
      double nearest = horizontal(c, cfg.start);
      for (const Vec3& target : truth) nearest = std::min(nearest, horizontal(c, target));
      if (nearest > kFalse) ++r.false_candidates;
    }
  }
  r.learned_candidates = users > 0 ? count / users : 0.0;
  r.learned_position_error_p90 = percentile(worst_error, 90.0);
}


// Adds the trials of one mode in (user, trial) order.
ModeResult merge_trials(const CaseStudyMode& mode, const std::vector<TrialResult>& trials, int users, int per_user) {
  ModeResult r;
  r.mode = mode.name;
  r.shared = mode.shared;
  Accumulator force, fatigue;
  double path_sum = 0.0, time_sum = 0.0, latency_sum = 0.0;
  double assisted_time = 0.0, assisted_light_time = 0.0, light_time = 0.0, measured_time = 0.0;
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
      assisted_time += t.assisted_time;
      assisted_light_time += t.assisted_light_time;
      light_time += t.light_time;
      measured_time += t.measured_time;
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
      r.mode_changes.merge(c.mode_changes);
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
  r.assisted_time = assisted_time;
  r.assisted_light_share = assisted_time > 0.0 ? assisted_light_time / assisted_time : 0.0;
  r.light_share = measured_time > 0.0 ? light_time / measured_time : 0.0;
  r.path_length = r.trials ? path_sum / r.trials : 0.0;
  r.completion_time = r.trials ? time_sum / r.trials : 0.0;
  r.task_time = time_sum;
  r.prediction_latency = latency_n ? latency_sum / latency_n : 0.0;
  return r;
}

}  // namespace

std::string_view to_string(CaseStudyTargets t) noexcept {
  switch (t) {
    case CaseStudyTargets::Given: return "given";
    case CaseStudyTargets::All: return "all";
    case CaseStudyTargets::Learned: return "learned";
  }
  return "unknown";
}

bool case_study_targets_from_string(std::string_view name, CaseStudyTargets& out) noexcept {
  for (auto t : {CaseStudyTargets::Given, CaseStudyTargets::All, CaseStudyTargets::Learned}) {
    if (to_string(t) == name) {
      out = t;
      return true;
    }
  }
  return false;
}


double mode_changes_per_minute(const ModeResult& m, ModeChangeCause cause) {
  return m.task_time > 0.0 ? 60.0 * static_cast<double>(m.mode_changes.count(cause)) / m.task_time : 0.0;
}

double mode_changes_per_minute(const ModeResult& m) {
  return m.task_time > 0.0 ? 60.0 * static_cast<double>(m.mode_changes.total()) / m.task_time : 0.0;
}

CaseStudyResult run_case_study(const CaseStudyRun& run) {
  run.config.validate();
  std::vector<const CaseStudyMode*> modes;
  for (const std::string& name : run.modes) modes.push_back(&case_study_mode(name));
  if (modes.empty()) throw std::invalid_argument("the case study needs at least one mode");
  const int users = run.config.users, per_user = run.config.trials;
  if (run.first_user < 0 || run.first_user > kCaseStudyMaxUsers - users)
    throw std::invalid_argument("first_user: must be in [0, " + std::to_string(kCaseStudyMaxUsers - users) + "] for " +
                                std::to_string(users) + " users");
  const int per_mode = users * per_user;
  const int total = per_mode * static_cast<int>(modes.size());
  // Every (mode, user, trial) has its own slot: the threads only decide who computes it. A job is one
  // trial; with learned targets it is a user's trials in order, on that user's store.
  std::vector<TrialResult> results(static_cast<std::size_t>(total));
  const bool learning = run.targets == CaseStudyTargets::Learned;
  const int trials_per_job = learning ? per_user : 1;
  const int jobs = total / trials_per_job;
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto work = [&] {
    for (int job = next.fetch_add(1); job < jobs; job = next.fetch_add(1)) {
      std::optional<LearnedTargetStore> store;
      if (learning) store.emplace(run.controller.target_learning);  // a new workcell: nothing learned
      for (int k = 0; k < trials_per_job; ++k) {
        const int slot = job * trials_per_job + k;
        const int m = slot / per_mode, user = run.first_user + (slot % per_mode) / per_user, trial = slot % per_user;
        // The same task order and noise in every mode: the comparison differs only in the controller.
        const unsigned seed = run.config.seed * 7919u + static_cast<unsigned>(user) * 104729u +
                              static_cast<unsigned>(trial) * 1299709u;
        run_trial(run, TrialSpec{modes[static_cast<std::size_t>(m)], user, trial, seed},
                  results[static_cast<std::size_t>(slot)], store ? &*store : nullptr);
        if (run.progress) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          run.progress(++done, total);
        }
      }
    }
  };
  // A trace is called every step: on one thread, in job order, so its caller needs no lock.
  const int threads = run.trace ? 1
                                : std::clamp(run.threads > 0 ? run.threads
                                                             : static_cast<int>(std::thread::hardware_concurrency()),
                                             1, jobs);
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
          next.store(jobs);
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
    merge_learning(run.config, run.targets, slice, users, per_user, r.modes.back());
  }
  r.targets = run.targets;
  return r;
}

}  // namespace sharc::sim
