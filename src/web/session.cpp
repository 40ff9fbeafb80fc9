#include "web/session.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace sharc::web {

namespace {
sim::SensorModel sensor_model(std::uint64_t seed) {
  sim::SensorModel m;  // an F/T sensor with its default noise and bias drift
  m.seed = static_cast<unsigned>(seed);
  return m;
}
Pose start_pose(const Vec3& position) {
  Pose p;
  p.position = position;
  return p;
}
// The ideal robot behind the interface: the delay counts control periods (the page's step).
sim::InterfacePlant robot(std::uint64_t seed, const std::string& interface, double period) {
  return sim::InterfacePlant(std::make_unique<sim::IdealPlant>(sensor_model(seed)), sim::interface_profile(interface),
                             period);
}
// The watch mode's operator: the population's median user, who reaches at 0.12 m/s.
sim::Operator median_operator(std::uint64_t seed) { return sim::Operator(sim::UserParams{}, seed); }
}  // namespace

Session::Session(const ControllerConfig& config, std::optional<MlpModel> model, const SessionOptions& options)
    : options_(options),
      model_(std::move(model)),
      learned_(config.target_learning),
      controller_(config, model_),
      config_(controller_.config()),
      plant_(robot(options.seed, options.interface, config.period)),
      operator_(median_operator(options.seed)),
      rng_(options.seed),
      candidates_(config.targets.candidates) {
  (void)learned_.load(config.targets.learned);  // validated with `config`
  controller_.attach_target_store(&learned_);
  reset();
}

void Session::grab(double x, double y) noexcept {
  if (!(std::isfinite(x) && std::isfinite(y)) || watching_) {
    release();
    return;
  }
  mouse_ = Vec3(x, y, 0.0);
  grabbing_ = true;
}

void Session::release() noexcept { grabbing_ = false; }

void Session::set_watch(bool on) {
  if (on == watching_) return;
  watching_ = on;
  grabbing_ = false;
  operator_.release();
  watch_goal_ = -1;
}

void Session::set_shared(bool on) noexcept { controller_.set_shared_enabled(on); }

std::string Session::set_admittance(double mass, double damping) {
  const std::string error = controller_.stage_live([&](LiveParameters& p) {
    p.mass = Vec3::Constant(mass);
    p.damping = Vec3::Constant(damping);
    return std::string();
  });
  if (error.empty()) controller_.live_accepted().apply_to(config_);
  return error;
}

std::string Session::set_prediction(std::string_view rule) {
  ControllerConfig next = config_;
  if (!prediction_rule_from_string(rule, next.targets.prediction))
    return "targets.prediction: '" + std::string(rule) + "' is not one of paper, belief";
  return reconfigure(std::move(next));
}

std::string Session::set_interface(std::string_view profile) {
  try {
    plant_ = robot(options_.seed, std::string(profile), controller_.config().period);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  options_.interface = std::string(profile);
  reset();
  return "";
}

std::string Session::set_target_source(std::string_view source) {
  ControllerConfig next = config_;
  if (!target_source_from_string(source, next.targets.source))
    return "targets.source: '" + std::string(source) + "' is not one of given, learned, both";
  return reconfigure(std::move(next));
}

std::string Session::reconfigure(ControllerConfig next) {
  next.targets.candidates = candidates_;
  next.shared.enabled = controller_.shared_enabled();
  try {
    next.validate();
  } catch (const ConfigError& e) {
    return e.what();
  }
  controller_ = Controller(next, model_);
  controller_.attach_target_store(&learned_);
  config_ = controller_.config();
  restart_controller();
  return "";
}

std::string Session::set_candidates(std::span<const Vec3> positions) {
  if (positions.size() > kMaxCandidates)
    return "targets.candidates: at most " + std::to_string(kMaxCandidates) + " candidates";
  for (const Vec3& p : positions)
    if (!p.allFinite()) return "targets.candidates: a position is not finite";
  if (!controller_.set_candidates(positions)) return "targets.candidates: refused by the controller";
  candidates_.assign(positions.begin(), positions.end());
  if (watching_) {
    operator_.release();
    watch_goal_ = -1;
  }
  return "";
}

void Session::restart_controller() {
  controller_.reset(plant_.pose());
  controller_.set_candidates(candidates_);
  // Until the first cycle, report what the controller does at start: it holds, taring first if
  // configured, then checking that the hand has let go.
  output_ = Output{};
  output_.pose_command = plant_.pose();
  output_.x_target = plant_.pose().position;
  output_.candidates = controller_.candidates();
  output_.mode = Mode::Hold;
  output_.status = controller_.config().wrench.tare_samples > 0 ? Status::Taring : Status::AwaitingRelease;
}

void Session::reset() {
  plant_.reset(start_pose(options_.start));
  operator_ = median_operator(options_.seed);
  rng_.reseed(options_.seed);
  watch_goal_ = -1;
  grabbing_ = false;
  hand_force_ = Vec3::Zero();
  restart_controller();
}

void Session::choose_watch_goal() {
  // A goal other than where the robot is: the candidates farther than twice the reach tolerance.
  const Vec3 x = plant_.pose().position;
  std::vector<int> choices;
  for (std::size_t i = 0; i < candidates_.size(); ++i)
    if ((candidates_[i] - x).norm() > 2.0 * controller_.config().targets.reach_tolerance)
      choices.push_back(static_cast<int>(i));
  if (choices.empty()) {
    watch_goal_ = -1;
    return;
  }
  watch_goal_ = choices[static_cast<std::size_t>(rng_.below(static_cast<std::uint64_t>(choices.size())))];
  operator_.reach(candidates_[static_cast<std::size_t>(watch_goal_)], options_.watch_dwell, plant_.time());
}

Wrench Session::hand_wrench() {
  Wrench w;
  if (watching_) {
    const auto phase = operator_.phase();
    // A new reach only once the controller is running: like a person at a real start (and the ROS
    // start scenario), the simulated operator keeps its hands off while the sensor is tared and the
    // release is checked, instead of pushing into the hold.
    const bool idle = phase == sim::Operator::Phase::Idle || phase == sim::Operator::Phase::Done;
    if (idle && output_.status == Status::Ok) choose_watch_goal();
    if (idle && output_.status != Status::Ok) watch_goal_ = -1;
    w = operator_.step(plant_.time(), sim::RobotState{plant_.pose().position, plant_.twist().linear});
  } else if (grabbing_) {
    const Vec3 stretch = mouse_ - plant_.pose().position;
    w.force = options_.spring_stiffness * Vec3(stretch.x(), stretch.y(), 0.0);
  }
  return w;
}

StepSummary Session::advance(int steps) {
  StepSummary summary;
  const int n = std::clamp(steps, 0, kMaxStepsPerAdvance);
  const double dt = controller_.config().period;
  for (int i = 0; i < n; ++i) {
    // The order of the case study's loop: the hand acts on the robot as it is, the plant moves and
    // senses, the controller reads the sensor and commands the next pose.
    const Wrench hand = hand_wrench();
    hand_force_ = hand.force;
    plant_.step(dt, hand);
    Input in;
    in.dt = dt;
    in.pose_measured = plant_.pose();
    in.wrench_sensor = plant_.sensed_wrench();
    if (controller_.update(in, output_) != Status::Ok) ++summary.steps_not_ok;
    plant_.command(output_.pose_command, output_.twist_command);
    const double f = hand.force.norm();
    summary.hand_force_peak = std::max(summary.hand_force_peak, f);
    summary.hand_force_last = f;
    ++summary.steps;
  }
  return summary;
}

}  // namespace sharc::web
