#pragma once
//! One interactive session of the browser page (web/): the core's Controller on the ideal plant
//! (sim::IdealPlant: the robot is where it is commanded, the wrist sensor adds its noise and drift)
//! behind the robot's interface (sim::InterfacePlant: profile none, or iiwa_stack's delay and ripple),
//! driven either by the user's mouse or by the simulated operator (sim::Operator) in "watch" mode.
//! Plain C++ above the core, so it is built and tested natively as well as compiled to WebAssembly.
//!
//! The mouse holds the handle through a virtual spring in the horizontal plane:
//!   F_hand = k (x_mouse - x_handle),  z component 0,
//! so the operator force is the spring's, and the robot's admittance decides how the handle follows.
//! Every step is one control period (config period, 1 ms by default); the page runs as many steps per
//! animation frame as real time has passed.

#include "sharc/controller.hpp"
#include "sharc/random.hpp"
#include "sim/interface.hpp"
#include "sim/operator.hpp"
#include "sim/plant.hpp"

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sharc::web {

struct SessionOptions {
  Vec3 start{0.35, 0.0, 0.30};     //!< end-effector start, base frame [m]
  double spring_stiffness = 300.0; //!< k of the mouse spring [N/m]: 10 cm of stretch = 30 N
  double watch_dwell = 0.8;        //!< the simulated operator's hands-off time at a reached goal [s]
  std::uint64_t seed = 1;          //!< sensor noise and the simulated operator's choices
  std::string interface = "none";  //!< the robot's interface profile (sim::interface_profiles())
};

//! What happened during one advance() call (one animation frame).
struct StepSummary {
  int steps = 0;
  double hand_force_peak = 0.0;  //!< largest |F_hand| over the steps [N]
  double hand_force_last = 0.0;  //!< |F_hand| of the last step [N]
  int steps_not_ok = 0;          //!< steps whose status was not Ok
};

class Session {
 public:
  //! At most this many steps per advance() call: a page that was hidden for a minute does not try to
  //! catch up a minute in one frame.
  static constexpr int kMaxStepsPerAdvance = 100;

  //! `config` must be valid (throws ConfigError otherwise); its candidates are the initial ones.
  Session(const ControllerConfig& config, std::optional<MlpModel> model, const SessionOptions& options = {});
  // The controller points at learned_: a copy or a move would leave it pointing at the old session's.
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  Session(Session&&) = delete;
  Session& operator=(Session&&) = delete;
  ~Session() = default;

  //! The mouse holds the handle, the spring's other end at (x, y) [m], base frame. A non-finite
  //! position lets go.
  void grab(double x, double y) noexcept;
  void release() noexcept;
  //! Watch mode: the simulated operator takes the handle and reaches for the candidates in turn.
  void set_watch(bool on);
  //! Shared (true) or passive (false, pure admittance) control.
  void set_shared(bool on) noexcept;
  //! New virtual mass M [kg] and damping D [N s/m], the same on every axis, changed in the running
  //! controller (the core's live path: no restart, no re-tare, the counters go on). Returns "" when the
  //! core accepts them, else the core's message naming the field, leaving everything as it was.
  std::string set_admittance(double mass, double damping);
  //! The target prediction rule by name ("paper" or "belief", targets.prediction). Returns "" when the
  //! core knows it (the rule is not a live parameter: the controller restarts at the current pose,
  //! taring and checking the release again), else why not.
  std::string set_prediction(std::string_view rule);
  //! The robot's interface by profile name ("none", "iiwa_stack"). Returns "" when known (the session
  //! then restarts at the start pose, as reset()), else why not, leaving everything as it was.
  std::string set_interface(std::string_view profile);
  //! Where the candidates come from by name ("given", "learned", "both": targets.source). Returns "" when
  //! the core knows it (not a live parameter: the controller restarts at the current pose, as for the
  //! prediction rule; the learned places are kept), else why not.
  std::string set_target_source(std::string_view source);
  //! Replaces the candidates; returns "" or why they were refused (leaving the old ones).
  std::string set_candidates(std::span<const Vec3> positions);
  //! Back to the start pose, with the current candidates, settings and mode.
  void reset();
  //! Runs `steps` control periods (clamped to [0, kMaxStepsPerAdvance]).
  StepSummary advance(int steps);

  [[nodiscard]] const Output& output() const noexcept { return output_; }
  [[nodiscard]] const Vec3& hand_force() const noexcept { return hand_force_; }
  [[nodiscard]] Vec3 handle() const { return plant_.pose().position; }
  [[nodiscard]] const Vec3& mouse() const noexcept { return mouse_; }
  [[nodiscard]] bool grabbing() const noexcept { return grabbing_; }
  [[nodiscard]] bool watching() const noexcept { return watching_; }
  [[nodiscard]] bool shared() const noexcept { return controller_.shared_enabled(); }
  //! The simulated operator's current goal (index into the candidates), -1: none.
  [[nodiscard]] int watch_goal() const noexcept { return watch_goal_; }
  [[nodiscard]] double time() const { return plant_.time(); }
  //! The configuration in force: the controller's, with the live changes it accepted.
  [[nodiscard]] const ControllerConfig& config() const noexcept { return config_; }
  [[nodiscard]] const std::vector<Vec3>& candidates() const noexcept { return candidates_; }
  //! The controller's view of them: virtual paths, classifications, selection.
  [[nodiscard]] std::span<const CandidateState> controller_candidates() const noexcept {
    return controller_.candidates();
  }
  [[nodiscard]] const SessionOptions& options() const noexcept { return options_; }
  //! The learned places (targets from demonstration): kept across the controller's restarts.
  [[nodiscard]] std::span<const PlaceState> learned_places() const noexcept { return learned_.places(); }
  //! Whether controller candidate `index` is a learned place rather than one of candidates().
  [[nodiscard]] bool candidate_learned(std::size_t index) const noexcept { return controller_.candidate_learned(index); }

 private:
  //! Replaces the controller by one with `next` (with the current candidates and mode) if the core
  //! accepts it: "" or the core's ConfigError text, leaving everything as it was.
  std::string reconfigure(ControllerConfig next);
  void restart_controller();
  void choose_watch_goal();
  Wrench hand_wrench();

  SessionOptions options_;
  std::optional<MlpModel> model_;
  LearnedTargetStore learned_;  //!< outlives controller_ (a new one on each reconfigure)
  Controller controller_;
  ControllerConfig config_;  //!< controller_'s configuration with the accepted live changes
  sim::InterfacePlant plant_;
  sim::Operator operator_;
  Rng rng_;
  std::vector<Vec3> candidates_;
  Output output_{};
  Vec3 hand_force_{Vec3::Zero()};
  Vec3 mouse_{Vec3::Zero()};
  bool grabbing_ = false;
  bool watching_ = false;
  int watch_goal_ = -1;
};

}  // namespace sharc::web
