#include "sim/dataset.hpp"

#include "sharc/random.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace sharc::sim {

namespace {

// Independent random streams of one user, all derived from the generator's seed.
enum Stream : std::uint64_t { kStreamScenario = 1, kStreamOperator = 2, kStreamSensor = 3, kStreamLab = 4 };
std::uint64_t stream_seed(std::uint64_t seed, int user, Stream s) {
  return derive_seed(derive_seed(seed, static_cast<std::uint64_t>(user) + 0x5eed), s);
}

// One closed-loop cycle: the hand pushes on the plant, the sensor measures, the controller updates, the
// plant takes the new command.
struct Loop {
  Controller& controller;
  IdealPlant& plant;
  Operator& op;
  double dt;
  Output out{};
  std::uint64_t cycles = 0;
  double path_length = 0.0;
  Vec3 velocity_read{Vec3::Zero()};  //!< the command x_c' the controller had during the last update

  void cycle() {
    const Pose before = plant.pose();
    const Wrench hand = op.step(plant.time(), RobotState{before.position, plant.twist().linear});
    plant.step(dt, hand);
    const Input in{dt, plant.pose(), plant.sensed_wrench(), 0.0};
    velocity_read = out.twist_command.linear;
    controller.update(in, out);
    plant.command(out.pose_command, out.twist_command);
    path_length += (plant.pose().position - before.position).norm();
    ++cycles;
  }
  void run_for(double seconds) {
    const auto n = static_cast<std::uint64_t>(std::llround(seconds / dt));
    for (std::uint64_t i = 0; i < n; ++i) cycle();
  }
};

Vec3 uniform_in_box(Rng& rng, const Vec3& lo, const Vec3& hi) {
  return Vec3(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
}

// A waypoint inside the box at a distance in [min_len, max_len] from `from` (rejection sampling; the
// farthest box corner if the box is too small for that).
Vec3 draw_waypoint(Rng& rng, const DatasetOptions& o, const Vec3& from) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const Vec3 p = uniform_in_box(rng, o.waypoint_min, o.waypoint_max);
    const double d = (p - from).norm();
    if (d >= o.min_path_length && d <= o.max_path_length) return p;
  }
  Vec3 best = o.waypoint_min;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 c((corner & 1) ? o.waypoint_max.x() : o.waypoint_min.x(), (corner & 2) ? o.waypoint_max.y() : o.waypoint_min.y(),
                 (corner & 4) ? o.waypoint_max.z() : o.waypoint_min.z());
    if ((c - from).norm() > (best - from).norm()) best = c;
  }
  return best;
}

// One simulated user of a dataset: their scenario stream, operator and sensor, and the plant standing at
// a start drawn from the scenario stream in the waypoint box.
struct SimulatedUser {
  Rng rng;
  Operator op;
  IdealPlant plant;
  Pose start;

  SimulatedUser(const DatasetOptions& o, int user)
      : rng(stream_seed(o.seed, user, kStreamScenario)),
        op(o.population.draw(o.seed, static_cast<std::uint64_t>(user)), stream_seed(o.seed, user, kStreamOperator)),
        plant(user_sensor(o, user)),
        start{uniform_in_box(rng, o.waypoint_min, o.waypoint_max), Quat::Identity()} {
    plant.reset(start);
  }

 private:
  static SensorModel user_sensor(const DatasetOptions& o, int user) {
    SensorModel sensor = o.sensor;
    sensor.seed = static_cast<unsigned>(stream_seed(o.seed, user, kStreamSensor) & 0xffffffffu);
    return sensor;
  }
};

void check(bool ok, const char* message) {
  if (!ok) throw std::invalid_argument(message);
}

// Before the operator may touch: the controller tares the sensor and then waits for a released handle.
double settle_time(const ControllerConfig& config) {
  return config.wrench.tare_samples * config.period + config.safety.release_time + 0.1;
}

// The lab recorder's start point of the segment that began at t_start: the measured position once
// its delay has passed (until then, the previous segment's, as the lab's node kept it).
struct LabStart {
  Vec3 p0{Vec3::Zero()};
  double take_at = 0.0;
  bool taken = true;
  void begin(double t_start, double delay) {
    take_at = t_start + delay;
    taken = false;
  }
  void update(double t, const Vec3& measured) {
    if (taken || t < take_at) return;
    p0 = measured;
    taken = true;
  }
};

}  // namespace

double lab_distance(const Vec3& p0, const Vec3& waypoint, double spacing, const Vec3& x) {
  const double length = (waypoint - p0).norm();
  if (!(length > 0.0) || !(spacing > 0.0)) return (x - p0).norm();
  const Vec3 u = (waypoint - p0) / length;
  double best = (x - p0).norm(), along = 0.0;
  for (int k = 1;; ++k) {
    along += spacing * k;  // s k (k + 1) / 2
    if (along > length) break;
    best = std::min(best, (x - (p0 + along * u)).norm());
  }
  return best;
}

namespace {

void check_options(const DatasetOptions& o, const ControllerConfig& config) {
  check(o.users >= 1 && o.users <= 100000, "users must be in [1, 100000]");
  check(o.first_user >= 0, "first user id must be >= 0");
  check(o.samples >= static_cast<std::size_t>(o.users) * kNumIntentions,
        "samples must be at least 4 per user (one per class)");
  check(o.sample_rate > 0.0 && o.sample_rate <= 1.0 / config.period, "sample rate must be in (0, 1 / period]");
  check((o.waypoint_max - o.waypoint_min).minCoeff() > 0.0, "waypoint box must have positive size");
  check(o.min_path_length > 0.0 && o.max_path_length >= o.min_path_length, "path lengths must be 0 < min <= max");
  check(o.end_progress > 0.0 && o.end_progress <= 1.0, "end progress must be in (0, 1]");
  check(o.episode_timeout > 0.0, "episode timeout must be > 0");
  check(o.min_robot_speed > 0.0 && o.max_robot_speed >= o.min_robot_speed, "robot speeds must be 0 < min <= max");
  check(o.lab_point_spacing > 0.0, "lab point spacing must be > 0");
  check(o.lab_start_delay >= 0.0, "lab start delay must be >= 0");
}

// The controller as the recording runs it.
ControllerConfig recording_config(const ControllerConfig& config_in, bool with_model, const DatasetOptions& o) {
  ControllerConfig config = config_in;
  config.targets.predict = false;  // waypoints are given by select_target(), as in the paper's protocol
  config.targets.candidates.clear();
  if (!with_model && !o.open_loop_guidance_yields) {
    // No force is ever "against" the guidance: it keeps the whole pull toward the waypoint.
    config.shared.yield_onset = 1e9;
    config.shared.yield_full = 2e9;
  }
  config.validate();
  return config;
}

// One segment toward `waypoint`, acted out with `intention`: rows are recorded until the quota is
// met or the segment ends. Returns the rows recorded.
std::size_t record_segment(Loop& loop, LabStart& lab, const Segment& path, Intention intention, int user,
                           const DatasetOptions& o, std::uint64_t decimation, std::size_t& quota,
                           std::vector<DatasetRow>& rows) {
  const double t_start = loop.plant.time();
  std::size_t recorded = 0;
  while (quota > 0) {
    loop.cycle();
    lab.update(loop.plant.time(), loop.plant.pose().position);
    if (loop.out.selected_target != 0) break;  // target reached: the segment is over
    // Rows as the lab's recorder took them: while the operator touches the handle and the force
    // is not zero (reference.md 3). Accompany, which the lab's file lacks, keeps its zero-force
    // rows: touching without contributing is a force inside the deadband, and the model has to
    // map F = 0 to it.
    const bool touching = loop.op.in_contact() && loop.out.status == Status::Ok;
    const bool force = loop.out.features.force_norm > 0.0 || intention == Intention::Accompany;
    if (touching && force && loop.cycles % decimation == 0) {
      Features features = loop.out.features;
      if (o.distance == DatasetOptions::Distance::Lab)
        features.distance = lab_distance(lab.p0, path.end, o.lab_point_spacing, loop.plant.pose().position);
      rows.push_back(DatasetRow{features, intention, user, loop.plant.time(), loop.out.force_base, loop.velocity_read,
                                path.end - path.start});
      --quota;
      ++recorded;
    }
    if (closest_point(path, loop.out.pose_command.position).progress >= o.end_progress) break;
    if (loop.plant.time() - t_start >= o.episode_timeout) break;
  }
  return recorded;
}

}  // namespace

std::vector<DatasetRow> generate_dataset(const ControllerConfig& config_in, const std::optional<MlpModel>& model,
                                         const DatasetOptions& o, const ProgressFn& progress) {
  check_options(o, config_in);
  const ControllerConfig config = recording_config(config_in, model.has_value(), o);
  const double dt = config.period;
  const auto decimation = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (o.sample_rate * dt))));

  std::vector<DatasetRow> rows;
  rows.reserve(o.samples);
  for (int u = 0; u < o.users; ++u) {
    const int user = o.first_user + u;
    // Rows of this user, and of each class, spread as evenly as the total allows.
    const std::size_t user_rows = o.samples / static_cast<std::size_t>(o.users) +
                                  (static_cast<std::size_t>(u) < o.samples % static_cast<std::size_t>(o.users) ? 1 : 0);
    std::array<std::size_t, kNumIntentions> quota{};
    for (std::size_t c = 0; c < kNumIntentions; ++c) quota[c] = user_rows / kNumIntentions + (c < user_rows % kNumIntentions ? 1 : 0);

    SimulatedUser su(o, user);
    Rng& rng = su.rng;
    Operator& op = su.op;
    IdealPlant& plant = su.plant;
    const Pose& start = su.start;
    ControllerConfig user_config = config;
    user_config.motion.max_velocity = rng.uniform(o.min_robot_speed, o.max_robot_speed);
    Controller controller(user_config, model);
    controller.reset(start);
    Loop loop{controller, plant, op, dt};
    loop.run_for(settle_time(config));
    Rng lab_rng(stream_seed(o.seed, user, kStreamLab));
    LabStart lab{plant.pose().position};

    // The lab's protocol: each class is acted out as one block of consecutive segments, the hand on
    // the handle throughout (pushes and rests), the classes in a shuffled order.
    std::array<std::size_t, kNumIntentions> order{0, 1, 2, 3};
    shuffle(order.begin(), order.end(), rng);
    for (const std::size_t c : order) {
      const Intention intention = kIntentions[c];
      int stalled = 0;
      while (quota[c] > 0) {
        const Vec3 from = loop.out.pose_command.position;
        const Vec3 waypoint = draw_waypoint(rng, o, from);
        controller.set_candidates(std::span<const Vec3>(&waypoint, 1));
        controller.select_target(0);
        const Segment path{from, waypoint};
        op.act(intention, path, plant.time());
        if (o.distance == DatasetOptions::Distance::Lab)
          lab.begin(plant.time(), lab_rng.uniform(0.0, o.lab_start_delay));
        const std::size_t recorded = record_segment(loop, lab, path, intention, user, o, decimation, quota[c], rows);
        stalled = recorded == 0 ? stalled + 1 : 0;
        if (stalled > 50) throw std::runtime_error("dataset generation makes no progress (no contact samples)");
        if (progress) progress(rows.size(), o.samples);
      }
      // The block is over: hands off, and the robot comes (nearly) to rest before the next class.
      op.release();
      loop.run_for(rng.uniform(0.3, 0.8));
      for (int i = 0; i < 3000 && loop.out.twist_command.linear.norm() > 0.02; ++i) loop.cycle();
    }
  }
  return rows;
}

std::vector<DatasetRow> generate_protocol_sessions(const ControllerConfig& config_in, const std::optional<MlpModel>& model,
                                                   const std::vector<ProtocolStepPlan>& steps, double max_velocity,
                                                   const DatasetOptions& o, const ProgressFn& progress) {
  check_options(o, config_in);
  const std::vector<Vec3> targets = config_in.targets.candidates;
  check(!steps.empty(), "the protocol has no steps");
  for (const auto& s : steps) {
    check(s.target >= 0 && static_cast<std::size_t>(s.target) < targets.size(),
          "a protocol step's target is not one of targets.candidates");
    check(s.duration > 0.0, "a protocol step's duration must be > 0");
  }
  ControllerConfig config = recording_config(config_in, model.has_value(), o);
  if (max_velocity > 0.0) config.motion.max_velocity = max_velocity;
  config.validate();
  const double dt = config.period;
  const auto decimation = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (o.sample_rate * dt))));
  std::vector<DatasetRow> rows;
  for (int u = 0; u < o.users; ++u) {
    const int user = o.first_user + u;
    SimulatedUser su(o, user);
    Operator& op = su.op;
    IdealPlant& plant = su.plant;
    const Pose& start = su.start;
    Controller controller(config, model);
    controller.reset(start);
    controller.set_candidates(targets);
    Loop loop{controller, plant, op, dt};
    loop.run_for(settle_time(config));
    for (const auto& s : steps) {
      const Vec3 from = loop.out.pose_command.position;
      const Segment path{from, targets[static_cast<std::size_t>(s.target)]};
      controller.select_target(s.target);
      Intention acting = s.intention;
      op.act(acting, path, plant.time());
      const double t_step = plant.time();
      bool changed = false;
      while (plant.time() - t_step < s.duration) {
        if (s.change_to && !changed && plant.time() - t_step >= s.change_after) {
          acting = *s.change_to;
          op.act(acting, path, plant.time());
          changed = true;
        }
        loop.cycle();
        if (loop.out.selected_target != s.target) break;  // reached: the step ends early
        const bool touching = op.in_contact() && loop.out.status == Status::Ok;
        const bool force = loop.out.features.force_norm > 0.0 || acting == Intention::Accompany;
        if (touching && force && loop.cycles % decimation == 0)
          rows.push_back(DatasetRow{loop.out.features, acting, user, plant.time(), loop.out.force_base,
                                    loop.velocity_read, path.end - path.start});
      }
    }
    op.release();
    if (progress) progress(static_cast<std::size_t>(u + 1), static_cast<std::size_t>(o.users));
  }
  return rows;
}

ForceStats force_stats(const std::vector<double>& f) {
  ForceStats s;
  s.samples = f.size();
  if (f.empty()) return s;
  double sum = 0.0, sum2 = 0.0, nz_sum = 0.0;
  std::size_t zeros = 0;
  for (double v : f) {
    sum += v;
    sum2 += v * v;
    s.max = std::max(s.max, v);
    if (v == 0.0) ++zeros;
    else nz_sum += v;
  }
  const auto n = static_cast<double>(f.size());
  s.mean = sum / n;
  s.std = std::sqrt(std::max(0.0, sum2 / n - s.mean * s.mean));
  s.zero_fraction = static_cast<double>(zeros) / n;
  s.nonzero_mean = zeros == f.size() ? 0.0 : nz_sum / static_cast<double>(f.size() - zeros);
  std::vector<double> sorted = f;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t q = 0; q < kReportQuantiles.size(); ++q) s.quantiles[q] = quantile_sorted(sorted, kReportQuantiles[q]);
  return s;
}

}  // namespace sharc::sim
