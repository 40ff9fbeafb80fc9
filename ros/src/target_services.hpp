#pragma once
//! sharc_node's services for the learned targets (std_srvs/Trigger each: the ROS build generates no
//! messages): ~teach_target makes the current measured position a candidate at once, ~forget_targets
//! clears the learned places, ~save_targets writes them to ~targets_file as a `targets:` block (the one
//! configuration format; written completely or not at all). The loop does the work and answers
//! (target_requests.hpp); each service waits for that answer, so a refusal reaches the caller.

#include "control_cycle.hpp"

#include "sharc/controller.hpp"

#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <string>

namespace sharc::ros1 {

//! ~targets_file (private parameter, "" if unset). If that file exists, its learned places replace
//! the configuration's targets.learned, so that a restarted node goes on with what it had learned
//! (throws io::InputError for a file that is not a valid configuration document).
std::string load_targets_file(const ros::NodeHandle& pnh, ControllerConfig& config);

class TargetServices {
 public:
  //! `targets_file`: where ~save_targets writes ("": it refuses); `period_s`: the loop's period (how
  //! long a service waits for its answer).
  TargetServices(ros::NodeHandle& pnh, ControlCycle& cycle, const ControllerConfig& config, std::string targets_file,
                 double period_s);

 private:
  bool on_teach(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_forget(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  //! Logs the answer (INFO, or WARN for a refusal) and fills the reply.
  static bool reply(std_srvs::Trigger::Response& res, bool success, const std::string& message, const char* service);

  ControlCycle& cycle_;
  TargetSource source_;
  std::string targets_file_;
  double timeout_s_;
  ros::ServiceServer teach_srv_, forget_srv_, save_srv_;
};

}  // namespace sharc::ros1
