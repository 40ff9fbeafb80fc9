#pragma once
//! sharc_node's guided recorder (docs/ROS.md, "Record your operators, train, deploy"). With a protocol
//! (~record_protocol, io/protocol.hpp) and a directory (~record_dir) the node offers
//!   ~record/start, ~record/stop        std_srvs/Trigger: begin the protocol / abandon it (the step in
//!                                      progress is dropped)
//!   ~record/mark_change                std_srvs/Trigger: the operator's button: "I change intention
//!                                      now" (to the step's planned class)
//!   ~record/change                     std_msgs/String, the same as a topic; a class name, or empty
//!                                      for the step's planned one
//! and publishes ~record/prompt (text, latched; also logged), ~record/step (JSON, latched: what the
//! current step asks, read by sharc_sim_node's operator), ~record/status (JSON), ~record/done (JSON,
//! latched, once the last step is written) and ~record/markers (the path to follow, for rviz).
//! Steps run on the spinner thread's timer: each selects its target (the loop's select request),
//! labels the rows with its class, and ends after its duration or when the robot reaches the
//! target. The rows themselves come from the control loop (recording_tap.hpp).

#include "io/protocol.hpp"
#include "io/recording_writer.hpp"
#include "recording_tap.hpp"

#include "sharc/controller.hpp"

#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/MarkerArray.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sharc::ros1 {

class Recorder {
 public:
  struct Hooks {
    std::function<void(int)> select_target;  //!< asks the loop to select candidate k
    std::function<bool()> commanding;        //!< the controller has started
  };
  //! Reads ~record_protocol (none: no recorder, make() returns nullptr) and ~record_dir. Throws
  //! io::InputError for a bad protocol, std::invalid_argument for a missing directory parameter.
  static std::unique_ptr<Recorder> make(ros::NodeHandle& pnh, const ControllerConfig& config, double rate_hz,
                                        const std::string& frame_id, const std::string& model_path, Hooks hooks);
  //! While recording, the protocol chooses the targets and the robot's speed: with ~record_protocol,
  //! targets.predict is turned off and motion.max_velocity is the protocol's (before the controller is
  //! built). Throws io::InputError or ConfigError for a bad value.
  static void adjust(const ros::NodeHandle& pnh, ControllerConfig& config);
  ~Recorder();

  //! The loop's side (control thread only).
  [[nodiscard]] RecordingTap& tap() noexcept { return tap_; }

 private:
  Recorder(ros::NodeHandle& pnh, io::Protocol protocol, std::vector<std::string> labels, std::vector<Vec3> targets,
           std::string dir, double rate_hz, std::string frame_id, std::string note, Hooks hooks);

  enum class State { Idle, Running, Finishing, Done };

  bool on_start(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_mark(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  void on_change(const std_msgs::String::ConstPtr& msg);
  void tick(const ros::WallTimerEvent&);

  //! Changes the label to `label`; "" when accepted, else why not.
  std::string mark(const std::string& label);
  void begin_step(std::size_t i);
  void send(int step, int label, bool discard_ended);
  void publish_step_json();
  void publish_status();
  void publish_markers();
  [[nodiscard]] int label_index(const std::string& label) const;
  [[nodiscard]] double elapsed() const;

  io::Protocol protocol_;
  std::vector<std::string> labels_;
  std::vector<Vec3> targets_;
  std::string dir_, frame_id_, note_;
  double rate_hz_;
  Hooks hooks_;

  RecordingTap tap_;
  std::unique_ptr<io::RecordingWriter> writer_;
  std::uint32_t seq_ = 0;
  State state_ = State::Idle;
  std::size_t step_ = 0;
  int label_ = 0;
  bool change_prompted_ = false;
  bool change_marked_ = false;
  ros::WallTime step_start_;
  std::uint64_t reached_at_start_ = 0;
  Vec3 path_start_{Vec3::Zero()};
  std::string prompt_;
  ros::WallTime last_status_, last_markers_;

  ros::ServiceServer start_srv_, stop_srv_, mark_srv_;
  ros::Subscriber change_sub_;
  ros::Publisher prompt_pub_, step_pub_, status_pub_, done_pub_, markers_pub_;
  ros::WallTimer timer_;
};

}  // namespace sharc::ros1
