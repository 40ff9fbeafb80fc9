#pragma once
//! A guided recording's protocol (docs/ROS.md, "Record your operators, train, deploy"): the steps an
//! operator performs, each a class of Table 1 toward a candidate target for a while, optionally
//! changing intention part way (e.g. coincide for 4 s, then oppose). The recorder in sharc_node
//! prompts and labels them; sharc_sim_node's simulated operator acts them out.
//!   protocol:
//!     version: 1
//!     max_velocity: 0.1   # optional: motion.max_velocity while recording [m/s]
//!     steps:
//!       - {class: coinciding, target: 1, duration: 6}
//!       - {class: coinciding, target: 0, duration: 8, change: {to: opposite, after: 4}}

#include "io/config_yaml.hpp"

#include <optional>
#include <string>
#include <vector>

namespace sharc::io {

inline constexpr int kProtocolVersion = 1;

struct ProtocolStep {
  std::string label;      //!< the class to perform
  int target = 0;         //!< index into targets.candidates: the path's goal
  double duration = 0.0;  //!< the step's length [s]; it ends early when the robot reaches the target
  //! A change of intention within the step: to `change_to` after `change_after` [s]; the operator
  //! marks it (the recorder's button), which is what relabels the rows.
  std::optional<std::string> change_to;
  double change_after = 0.0;
};

struct Protocol {
  std::string file;
  //! The robot's autonomous speed while recording (motion.max_velocity) [m/s]; unset: the
  //! configuration's. A slower robot makes longer paths, so a step lasts its duration.
  std::optional<double> max_velocity;
  std::vector<ProtocolStep> steps;
};

//! Reads the `protocol` section of `doc`. `labels`: the classes a step may name (the controller's
//! intention.behaviours); `num_targets`: the candidates a target may index (0: not checked). InputError
//! at the offending key for anything else.
[[nodiscard]] Protocol read_protocol(const ConfigDocument& doc, const std::vector<std::string>& labels,
                                     std::size_t num_targets);

}  // namespace sharc::io
