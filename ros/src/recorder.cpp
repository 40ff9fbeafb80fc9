#include "recorder.hpp"

#include "messages.hpp"

#include "io/config_yaml.hpp"
#include "io/error.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace sharc::ros1 {

namespace {
constexpr double kTickRate = 100.0;     //!< the step sequencer's timer [Hz]
constexpr double kStatusPeriod = 0.5;   //!< ~record/status at least this often [s]
constexpr double kMarkerPeriod = 1.0;   //!< ~record/markers [s]

nlohmann::json vec3(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
}  // namespace

std::unique_ptr<Recorder> Recorder::make(ros::NodeHandle& pnh, const ControllerConfig& config, double rate_hz,
                                         const std::string& frame_id, const std::string& model_path, Hooks hooks) {
  std::string protocol_path, dir;
  pnh.param<std::string>("record_protocol", protocol_path, "");
  if (protocol_path.empty()) return nullptr;
  pnh.param<std::string>("record_dir", dir, "");
  if (dir.empty())
    throw std::invalid_argument("~record_dir: a recording directory is needed with ~record_protocol");
  std::vector<std::string> labels;
  for (const auto& [name, behaviour] : config.intention.behaviours) labels.push_back(name);
  const io::Protocol protocol =
      io::read_protocol(io::load_yaml(protocol_path), labels, config.targets.candidates.size());
  std::string note = "sharc_node at " + std::to_string(rate_hz) + " Hz, model " +
                     (model_path.empty() ? std::string("none") : model_path);
  return std::unique_ptr<Recorder>(new Recorder(pnh, protocol, labels, config.targets.candidates, dir, rate_hz,
                                                frame_id, note, std::move(hooks)));
}

void Recorder::adjust(const ros::NodeHandle& pnh, ControllerConfig& config) {
  std::string protocol_path;
  if (!pnh.getParam("record_protocol", protocol_path) || protocol_path.empty()) return;
  config.targets.predict = false;
  // The labels are not needed to read the speed; make() checks the steps.
  const io::ConfigDocument doc = io::load_yaml(protocol_path);
  if (const YAML::Node v = doc.root["protocol"]["max_velocity"]) {
    config.motion.max_velocity = io::get_double(doc, v, "protocol.max_velocity");
    config.validate();
  }
}

Recorder::Recorder(ros::NodeHandle& pnh, io::Protocol protocol, std::vector<std::string> labels,
                   std::vector<Vec3> targets, std::string dir, double rate_hz, std::string frame_id, std::string note,
                   Hooks hooks)
    : protocol_(std::move(protocol)),
      labels_(std::move(labels)),
      targets_(std::move(targets)),
      dir_(std::move(dir)),
      frame_id_(std::move(frame_id)),
      note_(std::move(note)),
      rate_hz_(rate_hz),
      hooks_(std::move(hooks)) {
  start_srv_ = pnh.advertiseService("record/start", &Recorder::on_start, this);
  stop_srv_ = pnh.advertiseService("record/stop", &Recorder::on_stop, this);
  mark_srv_ = pnh.advertiseService("record/mark_change", &Recorder::on_mark, this);
  change_sub_ = pnh.subscribe("record/change", 10, &Recorder::on_change, this);
  prompt_pub_ = pnh.advertise<std_msgs::String>("record/prompt", 10, /*latch=*/true);
  step_pub_ = pnh.advertise<std_msgs::String>("record/step", 10, /*latch=*/true);
  status_pub_ = pnh.advertise<std_msgs::String>("record/status", 10);
  done_pub_ = pnh.advertise<std_msgs::String>("record/done", 1, /*latch=*/true);
  markers_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("record/markers", 2, /*latch=*/true);
  timer_ = pnh.createWallTimer(ros::WallDuration(1.0 / kTickRate), &Recorder::tick, this);
  prompt_ = "recording ready: " + std::to_string(protocol_.steps.size()) + " steps from " + protocol_.file +
            " into " + dir_ + "; call ~record/start";
  std_msgs::String m;
  m.data = prompt_;
  prompt_pub_.publish(m);
  publish_step_json();
  ROS_INFO("sharc_node: %s", prompt_.c_str());
}

Recorder::~Recorder() {
  // The loop has stopped (the node stops its threads first): the writer can go.
  tap_.set_writer(nullptr);
  writer_.reset();
}

int Recorder::label_index(const std::string& label) const {
  for (std::size_t i = 0; i < labels_.size(); ++i)
    if (labels_[i] == label) return static_cast<int>(i);
  return -1;
}

double Recorder::elapsed() const { return (ros::WallTime::now() - step_start_).toSec(); }

void Recorder::send(int step, int label, bool discard_ended) {
  tap_.command(RecordingTap::Command{step, label, discard_ended, ++seq_});
}

bool Recorder::on_start(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  res.success = false;
  if (state_ == State::Running || state_ == State::Finishing) {
    res.message = "refused: a recording is running (step " + std::to_string(step_ + 1) + ")";
    return true;
  }
  if (state_ == State::Done) {
    res.message = "refused: " + dir_ + " holds this session's recording; restart the node with a new ~record_dir";
    return true;
  }
  if (!hooks_.commanding()) {
    res.message = "refused: the controller has not started (waiting for a valid pose and wrench, or the tare)";
    return true;
  }
  io::RecordingInfo info;
  info.labels = labels_;
  info.rate_hz = rate_hz_;
  info.protocol = protocol_.file;
  info.note = note_;
  try {
    writer_ = std::make_unique<io::RecordingWriter>(dir_, info);
  } catch (const io::InputError& e) {
    res.message = std::string("refused: ") + e.what();
    ROS_ERROR("sharc_node: recording %s", res.message.c_str());
    return true;
  }
  tap_.set_writer(writer_.get());
  state_ = State::Running;
  begin_step(0);
  res.success = true;
  res.message = "recording " + std::to_string(protocol_.steps.size()) + " steps into " + dir_;
  return true;
}

bool Recorder::on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (state_ != State::Running) {
    res.success = false;
    res.message = "refused: no recording is running";
    return true;
  }
  send(-1, label_, /*discard_ended=*/true);
  hooks_.select_target(-1);
  state_ = State::Finishing;
  res.success = true;
  res.message = "stopped at step " + std::to_string(step_ + 1) + " (dropped); " +
                std::to_string(writer_->steps_committed()) + " steps kept in " + dir_;
  prompt_ = "recording stopped: " + res.message;
  std_msgs::String m;
  m.data = prompt_;
  prompt_pub_.publish(m);
  ROS_WARN("sharc_node: %s", prompt_.c_str());
  return true;
}

std::string Recorder::mark(const std::string& requested) {
  if (state_ != State::Running) return "no recording is running";
  const io::ProtocolStep& s = protocol_.steps[step_];
  std::string to = requested;
  if (to.empty()) {
    if (!s.change_to) return "step " + std::to_string(step_ + 1) + " plans no change: name the class";
    to = *s.change_to;
  }
  const int k = label_index(to);
  if (k < 0) return "'" + to + "' is not a class";
  if (k == label_) return "already " + to;
  label_ = k;
  change_marked_ = true;
  send(static_cast<int>(step_), label_, false);
  ROS_INFO("sharc_node: recording step %zu: the operator marks a change to %s at %.2f s", step_ + 1, to.c_str(),
           elapsed());
  publish_status();
  return "";
}

bool Recorder::on_mark(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const std::string why = mark("");
  res.success = why.empty();
  res.message = why.empty() ? "now " + labels_[static_cast<std::size_t>(label_)] : "refused: " + why;
  return true;
}

void Recorder::on_change(const std_msgs::String::ConstPtr& msg) {
  const std::string why = mark(msg->data);
  if (!why.empty()) ROS_WARN("sharc_node: ~record/change '%s' refused: %s", msg->data.c_str(), why.c_str());
}

void Recorder::begin_step(std::size_t i) {
  step_ = i;
  const io::ProtocolStep& s = protocol_.steps[i];
  label_ = label_index(s.label);
  change_prompted_ = change_marked_ = false;
  step_start_ = ros::WallTime::now();
  reached_at_start_ = tap_.targets_reached();
  path_start_ = tap_.position();
  hooks_.select_target(s.target);
  send(static_cast<int>(i), label_, false);
  const Vec3& g = targets_[static_cast<std::size_t>(s.target)];
  char buf[512];
  std::snprintf(buf, sizeof buf, "step %zu/%zu: %s toward target %d (%.2f, %.2f, %.2f) for %.1f s", i + 1,
                protocol_.steps.size(), s.label.c_str(), s.target, g.x(), g.y(), g.z(), s.duration);
  prompt_ = buf;
  if (s.change_to) {
    std::snprintf(buf, sizeof buf, "; after %.1f s change to %s and press ~record/mark_change", s.change_after,
                  s.change_to->c_str());
    prompt_ += buf;
  }
  std_msgs::String m;
  m.data = prompt_;
  prompt_pub_.publish(m);
  ROS_INFO("sharc_node: %s", prompt_.c_str());
  publish_step_json();
  publish_markers();
}

void Recorder::publish_step_json() {
  nlohmann::json j;
  j["steps"] = protocol_.steps.size();
  if (state_ == State::Running) {
    const io::ProtocolStep& s = protocol_.steps[step_];
    j["state"] = "step";
    j["step"] = step_;
    j["class"] = s.label;
    j["target"] = s.target;
    j["target_position"] = vec3(targets_[static_cast<std::size_t>(s.target)]);
    j["duration"] = s.duration;
    if (s.change_to) {
      j["change_to"] = *s.change_to;
      j["change_after"] = s.change_after;
    }
  } else {
    j["state"] = state_ == State::Idle ? "idle" : "done";
  }
  std_msgs::String m;
  m.data = j.dump();
  step_pub_.publish(m);
}

void Recorder::publish_status() {
  last_status_ = ros::WallTime::now();
  nlohmann::json j;
  static const char* names[] = {"idle", "running", "finishing", "done"};
  j["state"] = names[static_cast<int>(state_)];
  j["dir"] = dir_;
  j["steps"] = protocol_.steps.size();
  j["step"] = state_ == State::Running ? static_cast<int>(step_) : -1;
  j["label"] = labels_[static_cast<std::size_t>(label_)];
  j["cycles_recorded"] = tap_.cycles_recorded();
  j["rows_dropped"] = tap_.rows_dropped();
  j["rows_written"] = writer_ ? writer_->rows_written() : 0;
  j["steps_written"] = writer_ ? writer_->steps_committed() : 0;
  j["error"] = writer_ ? writer_->error() : std::string();
  std_msgs::String m;
  m.data = j.dump();
  status_pub_.publish(m);
}

void Recorder::publish_markers() {
  last_markers_ = ros::WallTime::now();
  visualization_msgs::MarkerArray a;
  const bool running = state_ == State::Running;
  const auto base = [&](int id, int type) {
    visualization_msgs::Marker m;
    m.header.frame_id = frame_id_;
    m.header.stamp = ros::Time::now();
    m.ns = "record";
    m.id = id;
    m.type = type;
    m.action = running ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    m.pose.orientation.w = 1.0;
    m.color.a = 1.0;
    return m;
  };
  const Vec3 goal = running ? targets_[static_cast<std::size_t>(protocol_.steps[step_].target)] : Vec3::Zero();
  visualization_msgs::Marker path = base(0, visualization_msgs::Marker::LINE_STRIP);
  path.scale.x = 0.01;
  path.color.g = 1.0;
  path.points = {point_to_msg(path_start_), point_to_msg(goal)};
  visualization_msgs::Marker target = base(1, visualization_msgs::Marker::SPHERE);
  target.pose.position = point_to_msg(goal);
  target.scale.x = target.scale.y = target.scale.z = 0.05;
  target.color.g = 1.0;
  visualization_msgs::Marker text = base(2, visualization_msgs::Marker::TEXT_VIEW_FACING);
  text.pose.position = point_to_msg(goal + Vec3(0.0, 0.0, 0.1));
  text.scale.z = 0.04;
  text.color.r = text.color.g = text.color.b = 1.0;
  text.text = prompt_;
  a.markers = {path, target, text};
  markers_pub_.publish(a);
}

void Recorder::tick(const ros::WallTimerEvent&) {
  const ros::WallTime now = ros::WallTime::now();
  if (state_ == State::Running) {
    const io::ProtocolStep& s = protocol_.steps[step_];
    const double t = elapsed();
    if (s.change_to && !change_prompted_ && t >= s.change_after) {
      change_prompted_ = true;
      prompt_ = "step " + std::to_string(step_ + 1) + ": change to " + *s.change_to + " now, and press ~record/mark_change";
      std_msgs::String m;
      m.data = prompt_;
      prompt_pub_.publish(m);
      ROS_INFO("sharc_node: %s", prompt_.c_str());
    }
    const bool reached = tap_.targets_reached() != reached_at_start_;
    if (t >= s.duration || reached) {
      if (step_ + 1 < protocol_.steps.size()) {
        begin_step(step_ + 1);
      } else {
        send(-1, label_, false);  // the last step ends, kept
        hooks_.select_target(-1);
        state_ = State::Finishing;
      }
    }
  }
  if (state_ == State::Finishing && tap_.acked() == seq_ && writer_->flush(0.0)) {
    const bool stopped = writer_->steps_committed() < protocol_.steps.size();
    state_ = stopped ? State::Idle : State::Done;
    nlohmann::json j;
    j["dir"] = dir_;
    j["steps_written"] = writer_->steps_committed();
    j["rows_written"] = writer_->rows_written();
    j["cycles_recorded"] = tap_.cycles_recorded();
    j["rows_dropped"] = tap_.rows_dropped();
    j["error"] = writer_->error();
    tap_.set_writer(nullptr);
    if (!stopped) {
      prompt_ = "recording done: " + std::to_string(writer_->steps_committed()) + " steps, " +
                std::to_string(writer_->rows_written()) + " rows in " + dir_;
      std_msgs::String m;
      m.data = prompt_;
      prompt_pub_.publish(m);
      m.data = j.dump();
      done_pub_.publish(m);
      ROS_INFO("sharc_node: %s", prompt_.c_str());
    }
    publish_step_json();
    publish_markers();
    publish_status();
    // A stopped session leaves its steps; the next ~record/start refuses the directory (it holds them).
  }
  if (state_ == State::Running && (now - last_markers_).toSec() >= kMarkerPeriod) publish_markers();
  if ((now - last_status_).toSec() >= kStatusPeriod) publish_status();
}

}  // namespace sharc::ros1
