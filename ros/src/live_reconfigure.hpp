#pragma once
//! dynamic_reconfigure for sharc_node's live parameters (sharc/live.hpp). The description, and with it
//! the generated sharc::LiveConfig, comes from SHARC_LIVE_PARAMETERS at build time (live_cfg_main.cpp,
//! names by live_names.hpp). A change goes through the core's one live path (Controller::stage_live:
//! validated like the YAML on the calling thread, taken in by the loop at a cycle boundary through a
//! lock-free mailbox); the controller is never rebuilt. dynamic_reconfigure's reply carries no error
//! text, so a refusal is logged, counted in ~status ("live"), and answered with the values in force.

#include "control_cycle.hpp"
#include "messages.hpp"

#include <boost/thread/recursive_mutex.hpp>
#include <dynamic_reconfigure/server.h>
#include <sharc/LiveConfig.h>

#include <cstdint>
#include <functional>
#include <string>

namespace sharc::ros1 {

//! The live values as a dynamic_reconfigure configuration.
[[nodiscard]] LiveConfig to_reconfigure(const LiveParameters& live);
//! A configuration's values over `live` (the generated LiveConfig has every parameter of the table).
void from_reconfigure(const LiveConfig& config, LiveParameters& live);

//! The verdict on one reconfigure request.
struct LiveVerdict {
  bool accepted = false;
  //! Accepted: the changes in words ("admittance.damping[0] 255 -> 100, ..."), "" when nothing changed;
  //! refused: the core's message naming the field, and the value asked for.
  std::string text;
};

//! Stages `config` as a whole on `cycle` (all of it or nothing). A refused change leaves the running
//! values as they were and rewrites `config` to them, so that dynamic_reconfigure publishes, stores and
//! returns what is in force rather than what was refused.
LiveVerdict reconfigure(ControlCycle& cycle, LiveConfig& config);

//! The dynamic_reconfigure server on the node's private namespace (~set_parameters,
//! ~parameter_descriptions, ~parameter_updates). Starts from the values in force (the YAML's), not from
//! the parameter server: a value left there by an earlier run is overwritten. Callbacks run on the
//! spinner thread; `report` gets the counts after each request.
class LiveReconfigure {
 public:
  using Report = std::function<void(const LiveStats&)>;
  LiveReconfigure(const ros::NodeHandle& pnh, ControlCycle& cycle, Report report);

 private:
  void on_request(LiveConfig& config, std::uint32_t level);

  ControlCycle& cycle_;
  Report report_;
  LiveStats stats_{};
  bool started_ = false;
  //! The server's lock, ours so that updateConfig() may be called (dynamic_reconfigure warns otherwise).
  boost::recursive_mutex mutex_;
  dynamic_reconfigure::Server<LiveConfig> server_;
};

}  // namespace sharc::ros1
