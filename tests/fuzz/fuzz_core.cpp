// libFuzzer target: the real-time core. The bytes pick a configuration (law, tank, prediction rule,
// taring, shared control, model, rotation), then decode into a sequence of operations on one
// Controller, each drawn from everything its API allows (the Op enum). After every update() the output
// is checked against the safety envelope with the same Monitor as the property tests
// (envelope_monitor.hpp); a violation prints the first one and traps.
//
// The measured pose comes from a robot of the fuzzer's own: it follows the command, lags it (first
// order), stops (a blocked arm) or jumps to a new place in the workspace box. Faults (NaN,
// infinite, huge values in one axis) are laid over the input for a number of cycles, then removed.
// reset() starts a new session for the monitor: the controller is told to restart at a pose.
//
// To cover a new API operation, add an Op before Count and a case in run_op(); old corpus entries keep
// decoding (an op byte is taken modulo Count, so they map onto different ops, still valid inputs).
#include "envelope_monitor.hpp"
#include "rule_model.hpp"

#include <sharc/controller.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <vector>

using namespace sharc;

namespace {

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  [[nodiscard]] bool empty() const { return pos_ >= size_; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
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
  RobotJump,           // the pose jumps to a point in or near the box, then follows
  Count
};

enum class RobotMode : std::uint8_t { Follow, Lag, Stop };

struct Fuzz {
  ControllerConfig config;
  Controller controller;
  test::Monitor monitor;
  Input input{};      // the persistent part: the operator's wrench, dt, sample age
  Output output{};
  Pose robot{};       // the measured pose the robot reports
  RobotMode robot_mode = RobotMode::Follow;
  double lag_time = 0.05;  // [s]
  std::vector<Vec3> candidates;
  long steps = 0;
  bool started = false;  // a cycle has run since construction or reset: X_c is initialised

  Fuzz(const ControllerConfig& c, std::optional<MlpModel> model, const Vec3& start)
      : config(c), controller(c, std::move(model)), monitor(c) {
    robot.position = start;
  }

  void step(const Input& in) {
    controller.update(in, output);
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
      case RobotMode::Stop: break;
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
      case Op::SetForce: input.wrench_sensor.force[b.u8() % 3] = b.value(200.0); break;
      case Op::SetTorque: input.wrench_sensor.torque[b.u8() % 3] = b.value(20.0); break;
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
        double bad = b.value(1e3);
        // A finite measured position outside the box is not fuzzed: the controller starts where the
        // robot says it is, and a tracking hold restarts the command on the robot (clamped into the box),
        // neither bounded by how far off the robot claims to be (docs/SAFETY.md, "How sharc is tested").
        // Such a position is NaN here instead, which the input check refuses.
        if (field == 2 && std::isfinite(bad)) {
          const int k = axis % 3;
          if (bad < config.safety.workspace_min[k] || bad > config.safety.workspace_max[k])
            bad = std::numeric_limits<double>::quiet_NaN();
        }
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
            c = Vec3(b.value(1.0), b.value(1.0), b.value(1.0));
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
        started = true;
        monitor = test::Monitor(config);  // a new session: the controller restarts at `robot`
        break;
      }
      case Op::RobotFollow: robot_mode = RobotMode::Follow; break;
      case Op::RobotLag:
        robot_mode = RobotMode::Lag;
        lag_time = b.range(0.001, 0.5);
        break;
      case Op::RobotStop: robot_mode = RobotMode::Stop; break;
      // Inside the box (see FaultBurst): a start outside it is a case of its own
      // (CoreSafetyLimits.StartingOutsideTheWorkspaceDoesNotJump).
      case Op::RobotJump: robot.position = point(b, -0.01); break;
      case Op::Count: break;
    }
  }
};

ControllerConfig configure(Bytes& b) {
  ControllerConfig c;
  const std::uint8_t k = b.u8(), m = b.u8();
  c.admittance.law = k % 3 == 0 ? AdmittanceLaw::Constant : (k % 3 == 1 ? AdmittanceLaw::Duchaine : AdmittanceLaw::Lecours);
  c.tank.enabled = (k / 3) % 2 == 1;
  c.targets.prediction = (k / 6) % 2 == 1 ? PredictionRule::Paper : PredictionRule::Belief;
  c.wrench.tare_samples = (k / 12) % 2 == 1 ? 20 : 0;
  c.shared.enabled = (m & 1) != 0;
  c.admittance.rotation_enabled = {(m & 2) != 0, (m & 4) != 0, (m & 8) != 0};
  c.safety.release_time = (m & 16) != 0 ? 0.0 : 0.05;
  c.wrench.lowpass_cutoff = (m & 32) != 0 ? 0.0 : 20.0;
  c.targets.candidates.clear();
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b(data, size);
  const ControllerConfig config = configure(b);
  const bool with_model = (b.u8() & 1) == 0;
  Fuzz f(config, with_model ? std::optional<MlpModel>(test::rule_model()) : std::nullopt, Vec3::Zero());
  f.robot.position = f.point(b, -0.01);
  f.input.dt = config.period;
  // Bounded work per input: at most 4096 operations and about 8 s of control cycles (enough for any
  // hold to release), so the fuzzer spends its time on many sequences rather than long ones.
  for (int ops = 0; ops < 4096 && f.steps < 8000 && !b.empty(); ++ops)
    f.run_op(static_cast<Op>(b.u8() % static_cast<std::uint8_t>(Op::Count)), b);
  return 0;
}
