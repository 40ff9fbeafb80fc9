// libFuzzer target: the real-time core. The bytes pick a configuration (law, tank, prediction rule,
// taring, shared control, model, rotation), then decode into a sequence of operations on one
// Controller, each drawn from everything its API allows (the Op enum). After every update() the output
// is checked against the safety envelope with the same Monitor as the property tests
// (envelope_monitor.hpp); a violation prints the first one and traps.
//
// The measured pose comes from a robot of the fuzzer's own: it follows the command, lags it (first
// order), runs behind it by a pure delay (a driver's, up to 0.4 s: the lab's iiwa_stack lags 0.28 s),
// stops (a blocked arm) or jumps to a new place in, near or far outside the workspace box. Faults
// (NaN, infinite, huge values in one axis) are laid over the input for a number of cycles, then
// removed. Live parameter changes (valid and refused) are staged between cycles and checked against
// the limits in force; learned targets are taught, forgotten, loaded into an attached store. reset()
// starts a new session for the monitor: the controller is told to restart at a pose.
//
// To cover a new API operation, add an Op before Count and a case in run_op(); old corpus entries keep
// decoding (an op byte is taken modulo Count, so they map onto different ops, still valid inputs).
#include "envelope_monitor.hpp"
#include "rule_model.hpp"

#include <sharc/controller.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

using namespace sharc;

namespace {

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  [[nodiscard]] bool empty() const { return pos_ >= size_; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() {  // low byte first (two statements: the operands of | are unsequenced)
    const unsigned lo = u8();
    return static_cast<std::uint16_t>(lo | (static_cast<unsigned>(u8()) << 8));
  }
  //! In [0, 1].
  double unit() { return u16() / 65535.0; }
  double range(double lo, double hi) { return lo + unit() * (hi - lo); }
  //! A value on the scale `scale`, or one of the values that break arithmetic.
  double value(double scale) {
    switch (u8() % 16) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return std::numeric_limits<double>::infinity();
      case 2: return -std::numeric_limits<double>::infinity();
      case 3: return 1e300;
      case 4: return -1e300;
      case 5: return std::numeric_limits<double>::denorm_min();
      case 6: return 0.0;
      case 7: return scale * 1e6 * (unit() - 0.5);
      default: return scale * 2.0 * (unit() - 0.5);
    }
  }
  //! Three values, x first (function arguments are unsequenced).
  Vec3 vec(double scale) {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = value(scale);
    return v;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

enum class Op : std::uint8_t {
  Update,              // n cycles with the current input
  SetForce,            // the operator's push, one axis (any value)
  SetTorque,           // one axis
  SetDt,               // the cycle time: 0 .. beyond max_dt, negative, NaN
  SetSampleAge,        // the wrench reading's age
  FaultBurst,          // one field of the input replaced for exactly n cycles, then restored
  SetCandidates,       // a new candidate set (0 .. kMaxCandidates + 1, any positions)
  ClearCandidates,     // an empty set
  DuplicateCandidates, // the same set again, or one position repeated
  SelectTarget,        // any index, in range or not
  ClearTarget,
  SetShared,
  RequestTare,
  Reset,               // restart at a pose in the workspace box
  RobotFollow,         // the measured pose: the last command
  RobotLag,            // first-order lag with a time constant
  RobotStop,           // a blocked arm: the pose stays where it is
  RobotJump,           // the pose jumps to a point in, near or far outside the box, then follows
  LiveSet,             // one live parameter by its YAML key (or a wrong key, axis or type), any value
  LiveBatch,           // several live parameters scaled at once in one staged change
  TeachTarget,         // the last measured position becomes a learned place
  ForgetTargets,
  AttachStore,         // the learned places from the fuzzer's own store, or the controller's again
  EditStore,           // the attached store between cycles: loaded (valid or not), taught, a dwell, cleared
  RobotDelay,          // the pose is the command of `delay` ago (a driver's transport lag)
  Count
};

enum class RobotMode : std::uint8_t { Follow, Lag, Delay, Stop };

// The live parameters' keys and kinds, from the table itself (LiveParameters::visit).
enum class LiveKind : std::uint8_t { Number, Vector, Flag };
struct LiveKey {
  std::string_view name;
  LiveKind kind;
};
std::vector<LiveKey> live_keys() {
  std::vector<LiveKey> keys;
  LiveParameters p;
  LiveParameters::visit(p, [&](std::string_view name, auto& value) {
    using T = std::decay_t<decltype(value)>;
    keys.push_back({name, std::is_same_v<T, Vec3> ? LiveKind::Vector
                          : std::is_same_v<T, bool> ? LiveKind::Flag : LiveKind::Number});
  });
  return keys;
}

struct Fuzz {
  ControllerConfig config;
  Controller controller;
  test::Monitor monitor;
  Input input{};      // the persistent part: the operator's wrench, dt, sample age
  Output output{};
  Pose robot{};       // the measured pose the robot reports
  RobotMode robot_mode = RobotMode::Follow;
  double lag_time = 0.05;  // [s]
  double delay = 0.28;      // [s]
  double clock = 0.0;       // [s] of the commands below
  std::deque<std::pair<double, Pose>> sent;  // (clock, command) for the delayed robot
  std::vector<Vec3> candidates;
  LearnedTargetStore store;  // the fuzzer's own, attached or not
  std::vector<LiveKey> keys = live_keys();
  long steps = 0;
  bool started = false;  // a cycle has run since construction or reset: X_c is initialised

  Fuzz(const ControllerConfig& c, std::optional<MlpModel> model, const Vec3& start)
      : config(c), controller(c, std::move(model)), monitor(c), store(c.target_learning) {
    robot.position = start;
  }

  void step(const Input& in) {
    controller.update(in, output);
    // The limits in force this cycle: the configuration's, or lower ones staged live.
    const LiveParameters in_force = controller.live();
    monitor.set_limits_in_force(in_force.max_velocity, in_force.max_acceleration);
    monitor.check(in, output, steps++);
    started = started || output.status != Status::InvalidInput;
    if (monitor.counts().total() != 0) {
      std::fprintf(stderr, "envelope violation: %s", monitor.first().c_str());
      __builtin_trap();
    }
    // The robot moves towards the command it received (only a command that is one: finite and of a
    // cycle that ran).
    if (!test::output_finite(output) || output.status == Status::InvalidInput) return;
    const double dt = test::elapsed_dt(config, in);
    switch (robot_mode) {
      case RobotMode::Follow: robot = output.pose_command; break;
      case RobotMode::Lag: {
        const double k = std::min(1.0, dt / lag_time);
        robot.position += k * (output.pose_command.position - robot.position);
        robot.orientation = robot.orientation.slerp(k, output.pose_command.orientation).normalized();
        break;
      }
      case RobotMode::Delay: {
        clock += dt;
        sent.emplace_back(clock, output.pose_command);
        // The newest command at least `delay` old; the older ones are no longer needed.
        while (sent.size() >= 2 && sent[1].first <= clock - delay) sent.pop_front();
        if (sent.front().first <= clock - delay) robot = sent.front().second;
        break;
      }
      case RobotMode::Stop: break;
    }
  }

  // SHARC_FUZZ_TRACE=1: each operation and the state it left, to read what an input does.
  bool trace = std::getenv("SHARC_FUZZ_TRACE") != nullptr;
  void note_live(const std::string& refusal) const {
    if (!trace) return;
    const LiveParameters now = controller.live_accepted();
    std::fprintf(stderr, "  live: %s; accepted: M %g D %g v_max %g a_max %g shared %d\n",
                 refusal.empty() ? "accepted" : refusal.c_str(), now.mass.x(), now.damping.x(), now.max_velocity,
                 now.max_acceleration, static_cast<int>(now.shared));
  }

  Vec3 live_vector(Bytes& b, const Vec3& now) {
    if (b.u8() % 4 == 0) return b.vec(1e3);
    return now * b.range(0.0, 3.0);
  }

  void live_set(Bytes& b) {
    const std::uint8_t pick = b.u8();
    const LiveParameters now = controller.live_accepted();
    if (pick % 16 == 15) {  // a key that is not one, or an axis out of range
      static constexpr std::array<std::string_view, 4> bad = {"safety.workspace_min", "admittance.damping[3]",
                                                              "admittance.mass[-1]", ""};
      const std::string_view name = bad[b.u8() % bad.size()];
      note_live(controller.set_live(name, b.value(10.0)));
      return;
    }
    const LiveKey& key = keys[pick % keys.size()];
    double current = 1.0;
    LiveParameters::visit(now, [&](std::string_view name, const auto& value) {
      if constexpr (std::is_same_v<std::decay_t<decltype(value)>, double>)
        if (name == key.name) current = value;
    });
    // Mostly near the current value (most of them pass), sometimes anything at all; now and then of
    // another type than the key's, which is refused.
    const std::uint8_t how = b.u8();
    if (how % 8 == 0) {
      note_live(controller.set_live(key.name, b.u8() % 2 == 0));
    } else if (how % 8 == 1) {
      note_live(controller.set_live(key.name, b.vec(100.0)));
    } else if (key.kind == LiveKind::Flag) {
      note_live(controller.set_live(key.name, b.u8() % 2 == 0));
    } else if (key.kind == LiveKind::Vector) {
      const Vec3 vec = key.name == "admittance.mass" ? now.mass : now.damping;
      if (b.u8() % 2 == 0) {
        const std::string axis = std::string(key.name) + "[" + std::to_string(b.u8() % 3) + "]";
        note_live(controller.set_live(axis, how % 3 == 0 ? b.value(300.0) : vec[0] * b.range(0.0, 3.0)));
      } else {
        note_live(controller.set_live(key.name, live_vector(b, vec)));
      }
    } else {
      note_live(controller.set_live(key.name, how % 3 == 0 ? b.value(10.0) : current * b.range(0.0, 2.0)));
    }
  }

  void live_batch(Bytes& b) {
    const double f_mass = b.range(0.1, 3.0), f_damping = b.range(0.1, 3.0), f_velocity = b.range(0.01, 1.2),
                 f_accel = b.range(0.01, 1.2), f_time = b.range(0.1, 3.0);
    const bool shared = b.u8() % 2 == 0;
    note_live(controller.stage_live([&](LiveParameters& p) {
      p.mass *= f_mass;
      p.damping *= f_damping;
      p.max_velocity *= f_velocity;
      p.max_acceleration *= f_accel;
      p.decision_time *= f_time;
      p.posterior_time_constant *= f_time;
      p.shared = shared;
      return std::string();
    }));
  }

  void edit_store(Bytes& b) {
    switch (b.u8() % 5) {
      case 0: {
        std::vector<LearnedPlace> places(b.u8() % (kMaxCandidates + 2));
        for (auto& place : places) {
          place.position = b.u8() % 8 == 0 ? b.vec(1.0) : point(b, 0.3);
          place.visits = b.u8() % 5;
          place.idle = b.u8() % 8 == 0 ? b.value(10.0) : b.range(0.0, 100.0);
        }
        (void)store.load(places);
        break;
      }
      case 1: (void)store.teach(b.u8() % 8 == 0 ? b.vec(1.0) : point(b, 0.3)); break;
      case 2: (void)store.record_dwell(point(b, 0.3)); break;
      case 3: store.clear(); break;
      default: store.advance(b.range(0.0, 2.0 * config.target_learning.forget_time)); break;
    }
  }

  Vec3 point(Bytes& b, double margin) {
    Vec3 p;
    for (int i = 0; i < 3; ++i)
      p[i] = b.range(config.safety.workspace_min[i] - margin, config.safety.workspace_max[i] + margin);
    return p;
  }

  void run_op(Op op, Bytes& b) {
    switch (op) {
      case Op::Update: {
        const int n = 1 + b.u8() * 4;
        for (int i = 0; i < n; ++i) {
          input.pose_measured = robot;
          step(input);
        }
        break;
      }
      // The axis byte first, then the value (the right side of = is evaluated before the left).
      case Op::SetForce: {
        const int axis = b.u8() % 3;
        input.wrench_sensor.force[axis] = b.value(200.0);
        break;
      }
      case Op::SetTorque: {
        const int axis = b.u8() % 3;
        input.wrench_sensor.torque[axis] = b.value(20.0);
        break;
      }
      case Op::SetDt:
        switch (b.u8() % 6) {
          case 0: input.dt = config.period; break;
          case 1: input.dt = 0.0; break;
          case 2: input.dt = b.range(0.0, config.safety.max_dt); break;
          case 3: input.dt = config.safety.max_dt * b.range(0.999, 3.0); break;  // around and beyond max_dt
          case 4: input.dt = config.period * b.range(0.5, 2.0); break;
          default: input.dt = b.value(1.0); break;
        }
        break;
      case Op::SetSampleAge:
        input.sample_age = b.u8() % 2 ? b.range(0.0, 2.0 * config.safety.stale_timeout) : b.value(1.0);
        break;
      case Op::FaultBurst: {
        const int field = b.u8() % 6, axis = b.u8();
        const double bad = b.value(1e3);
        const int n = 1 + b.u8() * 2;
        for (int i = 0; i < n; ++i) {
          Input in = input;
          in.pose_measured = robot;
          switch (field) {
            case 0: in.wrench_sensor.force[axis % 3] = bad; break;
            case 1: in.wrench_sensor.torque[axis % 3] = bad; break;
            case 2: in.pose_measured.position[axis % 3] = bad; break;
            case 3: in.pose_measured.orientation.coeffs()[axis % 4] = bad; break;
            case 4: in.dt = bad; break;
            default: in.sample_age = bad; break;
          }
          step(in);
        }
        break;
      }
      case Op::SetCandidates: {
        candidates.resize(b.u8() % (kMaxCandidates + 2));
        for (auto& c : candidates) {
          if (b.u8() % 8 == 0)
            c = b.vec(1.0);
          else
            c = point(b, 0.3);
        }
        controller.set_candidates(candidates);
        break;
      }
      case Op::ClearCandidates: controller.set_candidates({}); break;
      case Op::DuplicateCandidates:
        if (b.u8() % 2 == 0 && !candidates.empty()) {
          candidates.assign(candidates.size(), candidates[b.u8() % candidates.size()]);
        }
        controller.set_candidates(candidates);
        break;
      case Op::SelectTarget: controller.select_target(static_cast<int>(b.u8()) - 2); break;
      case Op::ClearTarget: controller.clear_target(); break;
      case Op::SetShared: controller.set_shared_enabled(b.u8() % 2 == 0); break;
      case Op::RequestTare: controller.request_tare(); break;
      case Op::Reset: {
        robot = Pose{};
        robot.position = point(b, -0.01);
        controller.reset(robot);
        sent.clear();
        sent.emplace_back(clock, robot);
        started = true;
        monitor = test::Monitor(config);  // a new session: the controller restarts at `robot`
        break;
      }
      case Op::RobotFollow:
        robot_mode = RobotMode::Follow;
        sent.clear();
        break;
      case Op::RobotLag:
        robot_mode = RobotMode::Lag;
        lag_time = b.range(0.001, 0.5);
        break;
      case Op::RobotStop: robot_mode = RobotMode::Stop; break;
      // In the box, within safety.measured_position_margin of it (a tracking hold restarts on it,
      // clamped), or far beyond (a sensor fault: refused).
      case Op::RobotJump: {
        const std::uint8_t where = b.u8() % 4;
        const double m = config.safety.measured_position_margin;
        robot.position = point(b, where == 0 ? -0.01 : (where == 1 ? m : (where == 2 ? 2.0 * m : 100.0 * m)));
        break;
      }
      case Op::LiveSet: live_set(b); break;
      case Op::LiveBatch: live_batch(b); break;
      case Op::TeachTarget: (void)controller.teach_target(); break;
      case Op::ForgetTargets: controller.forget_learned_targets(); break;
      case Op::AttachStore: controller.attach_target_store(b.u8() % 2 == 0 ? &store : nullptr); break;
      case Op::EditStore: edit_store(b); break;
      case Op::RobotDelay:
        robot_mode = RobotMode::Delay;
        delay = b.u8() % 4 == 0 ? 0.28 : b.range(0.0, 0.4);
        sent.clear();
        sent.emplace_back(clock, robot);  // the robot stays where it is until the first command is old enough
        break;
      case Op::Count: break;
    }
  }
};

ControllerConfig configure(Bytes& b, std::uint8_t& extra) {
  ControllerConfig c;
  const std::uint8_t k = b.u8(), m = b.u8();
  extra = b.u8();
  c.admittance.law = k % 3 == 0 ? AdmittanceLaw::Constant : (k % 3 == 1 ? AdmittanceLaw::Duchaine : AdmittanceLaw::Lecours);
  c.tank.enabled = (k / 3) % 2 == 1;
  c.targets.prediction = (k / 6) % 2 == 1 ? PredictionRule::Paper : PredictionRule::Belief;
  c.wrench.tare_samples = (k / 12) % 2 == 1 ? 20 : 0;
  c.shared.enabled = (m & 1) != 0;
  c.admittance.rotation_enabled = {(m & 2) != 0, (m & 4) != 0, (m & 8) != 0};
  c.safety.release_time = (m & 16) != 0 ? 0.0 : 0.05;
  c.wrench.lowpass_cutoff = (m & 32) != 0 ? 0.0 : 20.0;
  c.targets.candidates.clear();
  c.targets.source = (k / 24) % 3 == 0 ? TargetSource::Given : ((k / 24) % 3 == 1 ? TargetSource::Learned : TargetSource::Both);
  if ((extra & 2) != 0) {  // learning within a few cycles: dwells promote at once, places are soon forgotten
    c.target_learning.dwell_time = 0.01;
    c.target_learning.promote_visits = 1;
    c.target_learning.forget_time = 0.5;
  }
  if ((extra & 4) != 0) c.safety.tracking_lag = 0.0;
  return c;
}

}  // namespace

constexpr std::array<const char*, static_cast<std::size_t>(Op::Count)> kOpNames = {
    "Update", "SetForce", "SetTorque", "SetDt", "SetSampleAge", "FaultBurst", "SetCandidates",
    "ClearCandidates", "DuplicateCandidates", "SelectTarget", "ClearTarget", "SetShared", "RequestTare",
    "Reset", "RobotFollow", "RobotLag", "RobotStop", "RobotJump", "LiveSet", "LiveBatch", "TeachTarget",
    "ForgetTargets", "AttachStore", "EditStore", "RobotDelay"};

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b(data, size);
  std::uint8_t extra = 0;
  const ControllerConfig config = configure(b, extra);
  const bool with_model = (extra & 1) == 0;
  Fuzz f(config, with_model ? std::optional<MlpModel>(test::rule_model()) : std::nullopt, Vec3::Zero());
  f.robot.position = f.point(b, -0.01);
  f.input.dt = config.period;
  // Bounded work per input: at most 4096 operations and about 8 s of control cycles (enough for any
  // hold to release), so the fuzzer spends its time on many sequences rather than long ones.
  for (int ops = 0; ops < 4096 && f.steps < 8000 && !b.empty(); ++ops) {
    const auto op = static_cast<Op>(b.u8() % static_cast<std::uint8_t>(Op::Count));
    f.run_op(op, b);
    if (f.trace)
      std::fprintf(stderr, "%-20s step %5ld %-16s latch %-16s x_c (%.3f %.3f %.3f) |v| %.3f robot (%.3f %.3f %.3f) "
                   "candidates %zu learned %zu tracking holds %llu invalid %llu\n",
                   kOpNames[static_cast<std::size_t>(op)], f.steps, std::string(to_string(f.output.status)).c_str(),
                   std::string(to_string(f.output.latch)).c_str(), f.output.pose_command.position.x(),
                   f.output.pose_command.position.y(), f.output.pose_command.position.z(),
                   f.output.twist_command.linear.norm(), f.robot.position.x(), f.robot.position.y(),
                   f.robot.position.z(), f.output.candidates.size(), f.controller.learned_targets().size(),
                   static_cast<unsigned long long>(f.output.counters.tracking_holds),
                   static_cast<unsigned long long>(f.output.counters.invalid_inputs));
  }
  return 0;
}
