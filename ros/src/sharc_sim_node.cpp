//! sharc_sim_node: a simulated iiwa and a simulated operator behind iiwa_stack's topics, so sharc_node
//! runs unchanged against it on one machine.
//!   subscribes  <ns>/command/CartesianPose   (the controller's X_c)
//!   publishes   <ns>/state/CartesianPose     (tool pose, base frame)
//!               <ns>/state/CartesianWrench   (what the wrist sensor reads: sensor frame, noisy)
//!               ~hand_wrench (ground truth, base frame), ~status (JSON)
//!   services    ~pause_wrench (SetBool: true stops the wrench stream, to exercise the watchdog)
//!               ~operator_enabled (SetBool: the hand grabs / lets go of the handle)
//!   subscribes  ~operator_goal (Point, base frame: where the hand heads from its next grab on)
//! With a guided recording (sharc_node's ~record_protocol) the operator acts out each prompted step
//! (~record_step_topic, JSON): the dataset generator's class behaviours (Operator::act), the step's
//! change of intention at its time, marked on ~record_change_topic as an operator presses the button.
//! The physics runs at ~physics_rate on absolute deadlines (wall-clock paced); the hand is the
//! goal-directed operator heading for ~operator_target: src/sim/operator.hpp's Operator::reach. The
//! robot's interface (~interface, else the document's `interface` section) delays the commands and
//! adds the arm's ripple, as the real iiwa_stack arm does (docs/SIMULATION.md).

#include "io/config_yaml.hpp"
#include "io/error.hpp"
#include "messages.hpp"
#include "ros_config.hpp"
#include "rt_loop.hpp"
#include "sim/interface_config.hpp"
#include "sim/mujoco_plant.hpp"
#include "sim/operator.hpp"
#include "sim/plant.hpp"
#include "triple_buffer.hpp"

#include <geometry_msgs/Point.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/SetBool.h>

#include "sim_protocol_operator.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace sharc::ros1 {
namespace {

//! The newest command with the velocity implied by the previous one (the command topic carries no
//! twist; the plant uses it as feed-forward and the operator feels the robot's motion through it).
struct CommandSample {
  Pose pose_base{};
  Twist twist_base{};
  double stamp_s = 0.0;
  bool valid = false;
};

//! What the physics loop hands to the publishing thread at the state rate.
struct SimState {
  double t = 0.0;  //!< simulated time [s]
  Pose pose_base{};
  Wrench sensed_sensor{};
  Wrench hand_base{};
  bool hand_on = false;
  bool status_due = false;
  Vec3 goal_base{Vec3::Zero()};
  int goal_index = -1;
};

double number(const XmlRpc::XmlRpcValue& v) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(const_cast<XmlRpc::XmlRpcValue&>(v));
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(const_cast<XmlRpc::XmlRpcValue&>(v));
  throw std::invalid_argument("expected a number");
}

//! A private parameter that is a list of `n` numbers; false if absent.
bool list_param(const ros::NodeHandle& pnh, const std::string& name, int n, Eigen::VectorXd& out) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return false;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray || v.size() != n)
    throw std::invalid_argument("~" + name + ": expected a list of " + std::to_string(n) + " numbers");
  out.resize(n);
  for (int i = 0; i < n; ++i) out[i] = number(v[i]);
  return true;
}

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const RosConfig& ros_cfg, const ControllerConfig& config,
          sim::InterfaceConfig interface)
      : frame_id_(ros_cfg.frame_id) {
    std::string plant_name;
    pnh.param<std::string>("plant", plant_name, "mujoco");
    physics_rate_ = pnh.param("physics_rate", 1000.0);
    const double state_rate = pnh.param("state_rate", 200.0);
    if (!(physics_rate_ > 0.0 && state_rate > 0.0 && state_rate <= physics_rate_))
      throw std::invalid_argument("~physics_rate and ~state_rate must be > 0 with state_rate <= physics_rate");
    state_every_ = std::max(1, static_cast<int>(std::lround(physics_rate_ / state_rate)));
    status_every_ = std::max(1, static_cast<int>(std::lround(physics_rate_ / 10.0)));
    start_delay_s_ = pnh.param("operator_start_delay", 3.0);
    rt_priority_ = pnh.param("rt_priority", 0);
    if (rt_priority_ < 0 || rt_priority_ > 99) throw std::invalid_argument("~rt_priority: must be in [0, 99]");
    // The parameters of the former "simple" hand: refused rather than silently ignored.
    for (const char* removed : {"operator_model", "operator_max_force", "operator_speed", "operator_gain",
                                "operator_slow_radius"})
      if (pnh.hasParam(removed))
        throw std::invalid_argument(std::string("~") + removed +
                                    ": no longer a parameter (the operator is always sim::Operator; see docs/ROS.md)");
    // The project's operator model with its median user; goal-directed reaches (Operator::reach).
    // ~operator_user >= 0: that user of the documented population (seeded by ~operator_seed), else the median.
    const auto operator_seed = static_cast<std::uint64_t>(pnh.param("operator_seed", 1));
    const int operator_user = pnh.param("operator_user", -1);
    const sim::UserParams user = operator_user >= 0
                                     ? sim::UserPopulation{}.draw(operator_seed, static_cast<std::uint64_t>(operator_user))
                                     : sim::UserParams{};
    operator_ = std::make_unique<sim::Operator>(user, operator_seed);
    operator_give_up_s_ = pnh.param("operator_give_up", 60.0);
    if (!(operator_give_up_s_ > 0.0)) throw std::invalid_argument("~operator_give_up: must be > 0 [s]");

    // The goal: an index into the configuration's candidates, or a position [x, y, z].
    XmlRpc::XmlRpcValue target;
    if (!pnh.getParam("operator_target", target)) target = 0;
    if (target.getType() == XmlRpc::XmlRpcValue::TypeInt) {
      const int i = static_cast<int>(target);
      if (i < 0 || static_cast<std::size_t>(i) >= config.targets.candidates.size())
        throw std::invalid_argument("~operator_target: " + std::to_string(i) + " is not an index of targets.candidates");
      goal_base_ = config.targets.candidates[static_cast<std::size_t>(i)];
      goal_index_ = i;
    } else {
      Eigen::VectorXd g;
      list_param(pnh, "operator_target", 3, g);
      goal_base_ = g.head<3>();
    }

    Pose start;
    start.position = Vec3(0.5, 0.0, 0.45);
    start.orientation = Quat(0.0, 1.0, 0.0, 0.0);  // w, x, y, z: tool z axis pointing down
    Eigen::VectorXd v;
    if (list_param(pnh, "start_position", 3, v)) start.position = v.head<3>();
    if (list_param(pnh, "start_orientation", 4, v)) start.orientation = Quat(v[3], v[0], v[1], v[2]).normalized();

    sim::SensorModel sensor;
    sensor.force_noise_std = pnh.param("sensor_noise", sensor.force_noise_std);
    std::unique_ptr<sim::Plant> robot;
    if (plant_name == "ideal") {
      robot = std::make_unique<sim::IdealPlant>(sensor);
    } else if (plant_name == "mujoco") {
      sim::MujocoIiwaConfig mj;
      mj.sensor = sensor;
      mj.sensor_sees_handle_load = false;  // an ideally compensated sensor: the node's config has no tool mass
      robot = std::make_unique<sim::MujocoIiwaPlant>(mj);
    } else {
      throw std::invalid_argument("~plant: expected 'mujoco' or 'ideal', got '" + plant_name + "'");
    }
    std::string interface_name;
    if (pnh.getParam("interface", interface_name) && !interface_name.empty()) {
      try {
        interface = sim::interface_profile(interface_name);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("~interface: ") + e.what());
      }
    }
    interface_name_ = interface.profile;
    // The delay counts physics steps: commands arrive between them and are held (sample and hold).
    plant_ = sim::behind_interface(std::move(robot), interface, 1.0 / physics_rate_);
    plant_name_ = plant_name;
    plant_->reset(start);

    const std::string ns = ros_cfg.robot_namespace;
    const auto hints = ros::TransportHints().tcpNoDelay();
    command_sub_ = nh.subscribe(resolve_topic(ns, ros_cfg.command_pose_topic), 1, &SimNode::on_command, this, hints);
    pose_pub_ = nh.advertise<geometry_msgs::PoseStamped>(resolve_topic(ns, ros_cfg.state_pose_topic), 10);
    wrench_pub_ = nh.advertise<geometry_msgs::WrenchStamped>(resolve_topic(ns, ros_cfg.state_wrench_topic), 10);
    hand_pub_ = pnh.advertise<geometry_msgs::WrenchStamped>("hand_wrench", 10);
    status_pub_ = pnh.advertise<std_msgs::String>("status", 10);
    pause_srv_ = pnh.advertiseService("pause_wrench", &SimNode::on_pause, this);
    protocol_.advertise(nh, pnh.param<std::string>("record_step_topic", "/sharc/record/step"),
                        pnh.param<std::string>("record_change_topic", "/sharc/record/change"));
    hand_srv_ = pnh.advertiseService("operator_enabled", &SimNode::on_operator, this);
    goal_sub_ = pnh.subscribe("operator_goal", 1, &SimNode::on_goal, this);
    // The frames sharc_node expects (the same document configures both); "" there means any.
    pose_msg_.header.frame_id = ros_cfg.pose_frame().empty() ? frame_id_ : ros_cfg.pose_frame();
    // The sensor frame (= tool frame, sensor_to_tool identity).
    wrench_msg_.header.frame_id = ros_cfg.state_wrench_frame.empty() ? "tool" : ros_cfg.state_wrench_frame;
    hand_msg_.header.frame_id = frame_id_;
    wrench_paused_.store(pnh.param("pause_wrench", false));

    ROS_INFO("sharc_sim_node: %s plant (interface %s) at %.0f Hz, state at %.0f Hz; the operator heads for "
             "[%.3f %.3f %.3f]%s, %s",
             plant_name_.c_str(), interface_name_.c_str(), physics_rate_, physics_rate_ / state_every_, goal_base_.x(), goal_base_.y(),
             goal_base_.z(), goal_index_ >= 0 ? (" (candidate " + std::to_string(goal_index_) + ")").c_str() : "",
             start_delay_s_ >= 0.0 ? ("starting " + std::to_string(start_delay_s_) + " s after the first command").c_str()
                                   : "starting on ~operator_enabled");
  }

  ~SimNode() { stop(); }
  void start() {
    threads_.start([this] { loop(); }, [this] { publish_loop(); });
  }
  void stop() { threads_.stop(); }

 private:
  void on_command(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    const double stamp = msg->header.stamp.toSec();
    CommandSample& s = command_in_.back();
    s.pose_base = pose_from_msg(msg->pose);
    s.twist_base = Twist{};
    const double dt = stamp - last_command_.stamp_s;
    if (last_command_.valid && dt > 0.0 && dt < 0.1)
      s.twist_base.linear = (s.pose_base.position - last_command_.pose_base.position) / dt;
    s.stamp_s = stamp;
    s.valid = true;
    last_command_ = s;
    command_in_.commit();
  }
  bool on_pause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    wrench_paused_.store(req.data);
    res.success = true;
    res.message = req.data ? "wrench stream paused" : "wrench stream resumed";
    ROS_INFO("sharc_sim_node: %s", res.message.c_str());
    return true;
  }
  bool on_operator(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    operator_request_.store(req.data ? 1 : 0);
    res.success = true;
    res.message = req.data ? "operator grabs the handle" : "operator lets go";
    return true;
  }

  void on_goal(const geometry_msgs::Point::ConstPtr& msg) {
    const Vec3 goal(msg->x, msg->y, msg->z);
    if (!goal.allFinite()) {
      ROS_WARN("sharc_sim_node: ~operator_goal (%g, %g, %g) refused: not finite", goal.x(), goal.y(), goal.z());
      return;
    }
    const std::lock_guard<std::mutex> lock(goal_mutex_);
    goal_request_ = goal;
    goal_requested_ = true;
  }

  // A simulated robot that stalls looks like a sensor dropout to the controller: on a busy machine the
  // physics and its publisher can run SCHED_FIFO (~rt_priority), below sharc_node's loop.
  void realtime(int priority, const char* what) const {
    if (priority <= 0) return;
    const std::string err = make_thread_realtime(priority, false);
    if (!err.empty()) ROS_WARN("sharc_sim_node: %s at normal priority: %s", what, err.c_str());
  }

  void loop() {
    realtime(rt_priority_, "physics thread");
    const double dt = 1.0 / physics_rate_;
    PeriodicClock clock(dt);
    clock.start();
    std::uint64_t tick = 0;
    double first_command_time = -1.0;
    bool hand_on = false;
    std::uint64_t last_status_tick = 0;
    while (!threads_.stopping()) {
      clock.wait();
      ++tick;
      const double t = plant_->time();
      if (command_in_.update()) {
        const CommandSample& c = command_in_.front();
        plant_->command(c.pose_base, c.twist_base);
        if (first_command_time < 0.0) first_command_time = t;
      }
      bool was_on = hand_on;
      if (const int r = operator_request_.exchange(-1); r >= 0) hand_on = r == 1;
      if (!hand_on && start_delay_s_ >= 0.0 && first_command_time >= 0.0 && t - first_command_time >= start_delay_s_ &&
          !auto_started_) {
        hand_on = true;
        auto_started_ = true;
      }
      const Pose pose = plant_->pose();
      const Vec3 velocity = plant_->twist().linear;
      // A prompted step of a guided recording takes the hand over from the reach.
      if (protocol_.step(t, pose.position, *operator_, hand_on)) was_on = hand_on;
      if (hand_on && !was_on && !protocol_.acting()) {
        // A new goal is taken at a grab; never waited for (the staging side holds the lock briefly).
        if (goal_mutex_.try_lock()) {
          if (goal_requested_) {
            goal_base_ = goal_request_;
            goal_index_ = -1;
            goal_requested_ = false;
          }
          goal_mutex_.unlock();
        }
        operator_->reach(goal_base_, 1e9, t, 0.02, operator_give_up_s_);
      }
      if (!hand_on && was_on) operator_->release();
      const Wrench hand = operator_->step(t, sim::RobotState{pose.position, velocity});
      plant_->step(dt, hand);

      // Publishing (serialisation, sockets) happens in another thread, so it cannot stall the physics.
      if (tick % static_cast<std::uint64_t>(state_every_) == 0) {
        SimState& out = state_out_.back();
        out.t = plant_->time();
        out.pose_base = plant_->pose();
        out.sensed_sensor = plant_->sensed_wrench();
        out.hand_base = hand;
        out.hand_on = hand_on;
        out.goal_base = goal_base_;
        out.goal_index = goal_index_;
        out.status_due = tick - last_status_tick >= static_cast<std::uint64_t>(status_every_);
        if (out.status_due) last_status_tick = tick;
        state_out_.commit();
        threads_.notify();
      }
    }
  }

  void publish_loop() {
    realtime(rt_priority_ > 1 ? rt_priority_ - 1 : 0, "state publisher");
    while (!threads_.stopping()) {
      threads_.wait();
      if (!state_out_.update()) continue;
      const SimState& s = state_out_.front();
      const ros::Time now = ros::Time::now();
      pose_msg_.header.stamp = now;
      pose_to_msg(s.pose_base, pose_msg_.pose);
      pose_pub_.publish(pose_msg_);
      if (!wrench_paused_.load()) {
        wrench_msg_.header.stamp = now;
        wrench_to_msg(s.sensed_sensor, wrench_msg_.wrench);
        wrench_pub_.publish(wrench_msg_);
      }
      hand_msg_.header.stamp = now;
      wrench_to_msg(s.hand_base, hand_msg_.wrench);
      hand_pub_.publish(hand_msg_);
      if (s.status_due) publish_status(s);
      protocol_.publish_pending();
    }
  }

  void publish_status(const SimState& st) {
    const Vec3& x = st.pose_base.position;
    const auto vec3 = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    const nlohmann::json status = {{"t", st.t},
                                   {"plant", plant_name_},
                                   {"interface", interface_name_},
                                   {"hand_enabled", st.hand_on},
                                   {"wrench_paused", wrench_paused_.load()},
                                   {"goal", vec3(st.goal_base)},
                                   {"goal_index", st.goal_index},
                                   {"position", vec3(x)},
                                   {"distance_to_goal", (st.goal_base - x).norm()},
                                   {"hand_force", vec3(st.hand_base.force)}};
    status_msg_.data = status.dump();
    status_pub_.publish(status_msg_);
  }

  std::string frame_id_;
  std::string plant_name_;
  std::string interface_name_;
  std::unique_ptr<sim::Plant> plant_;
  std::unique_ptr<sim::Operator> operator_;
  ProtocolOperator protocol_;
  double operator_give_up_s_ = 60.0;
  Vec3 goal_base_{Vec3::Zero()};  // physics thread (and the constructor)
  int goal_index_ = -1;
  std::mutex goal_mutex_;         // guards the two below: ~operator_goal -> physics thread
  Vec3 goal_request_{Vec3::Zero()};
  bool goal_requested_ = false;
  double physics_rate_ = 1000.0;
  int state_every_ = 5;
  int status_every_ = 100;
  double start_delay_s_ = 3.0;
  int rt_priority_ = 0;
  bool auto_started_ = false;

  CommandSample last_command_{};  // callback thread only
  TripleBuffer<CommandSample> command_in_;
  std::atomic<bool> wrench_paused_{false};
  std::atomic<int> operator_request_{-1};
  TripleBuffer<SimState> state_out_;
  LoopThreads threads_;  // loop() and publish_loop()

  ros::Subscriber command_sub_, goal_sub_;
  ros::Publisher pose_pub_, wrench_pub_, hand_pub_, status_pub_;
  ros::ServiceServer pause_srv_, hand_srv_;
  geometry_msgs::PoseStamped pose_msg_;
  geometry_msgs::WrenchStamped wrench_msg_, hand_msg_;
  std_msgs::String status_msg_;
};

}  // namespace
}  // namespace sharc::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "sharc_sim");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  using namespace sharc;
  std::string config_path, overlay_path;
  pnh.param<std::string>("config", config_path, SHARC_ROS_DEFAULT_CONFIG);
  pnh.param<std::string>("overlay", overlay_path, "");
  std::unique_ptr<ros1::SimNode> node;
  try {
    io::ConfigDocument doc = io::load_yaml(config_path);
    if (!overlay_path.empty()) doc = ros1::merge_overlay(doc, io::load_yaml(overlay_path));
    const ros1::RosConfig ros_cfg = ros1::ros_config(doc);
    const ControllerConfig config = io::controller_config(doc);
    node = std::make_unique<ros1::SimNode>(nh, pnh, ros_cfg, config, sim::interface_config(doc));
  } catch (const std::exception& e) {
    ROS_FATAL("sharc_sim_node: %s", e.what());
    return 2;
  }
  node->start();
  ros::spin();
  node->stop();
  return 0;
}
