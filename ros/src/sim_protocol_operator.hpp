#pragma once
//! sharc_sim_node's operator during a guided recording: each step sharc_node's recorder prompts
//! (~record/step, JSON) is acted out with the dataset generator's class behaviours (sim::Operator::act,
//! the same code `sharc generate` records with), about the path from where the robot is at the step's
//! start to the step's target; a planned change of intention is acted at its time and then marked on
//! the recorder's button topic, as an operator presses it after changing. The JSON is parsed on the
//! spinner thread; the physics thread takes the step through a triple buffer (no lock, no allocation),
//! and the button press goes to the publishing thread through an atomic.

#include "sim/operator.hpp"
#include "triple_buffer.hpp"

#include <nlohmann/json.hpp>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

namespace sharc::ros1 {

class ProtocolOperator {
 public:
  void advertise(ros::NodeHandle& nh, const std::string& step_topic, const std::string& change_topic) {
    step_sub_ = nh.subscribe(step_topic, 10, &ProtocolOperator::on_step, this);
    change_pub_ = nh.advertise<std_msgs::String>(change_topic, 10);
  }

  //! Physics thread, every step: takes a new prompt, or acts the planned change. True when the hand
  //! was put on or taken off (`hand_on` updated).
  bool step(double t, const Vec3& position, sim::Operator& op, bool& hand_on) {
    if (in_.update()) {
      const Prompt& p = in_.front();
      if (p.acting) {
        path_ = Segment{position, p.target_base};
        op.act(p.intention, path_, t);
        start_t_ = t;
        changed_ = false;
        acting_ = true;
        hand_on = true;
        return true;
      }
      if (acting_) {
        op.release();
        acting_ = false;
        hand_on = false;
        return true;
      }
      return false;
    }
    const Prompt& p = in_.front();
    if (acting_ && p.change && !changed_ && t - start_t_ >= p.change_after) {
      op.act(p.change_to, path_, t);
      changed_ = true;
      press_.store(static_cast<int>(p.change_to), std::memory_order_release);
    }
    return false;
  }
  [[nodiscard]] bool acting() const noexcept { return acting_; }

  //! Publishing thread: the button, once pressed.
  void publish_pending() {
    const int k = press_.exchange(-1, std::memory_order_acquire);
    if (k < 0) return;
    std_msgs::String m;
    m.data = std::string(sim::to_string(static_cast<sim::Intention>(k)));
    change_pub_.publish(m);
  }

 private:
  struct Prompt {
    bool acting = false;  //!< a step is running (else: idle or done: hands off)
    sim::Intention intention = sim::Intention::Accompany;
    Vec3 target_base{Vec3::Zero()};
    bool change = false;
    sim::Intention change_to = sim::Intention::Accompany;
    double change_after = 0.0;
  };

  static std::optional<sim::Intention> intention_of(const std::string& name) {
    for (const sim::Intention i : sim::kIntentions)
      if (sim::to_string(i) == name) return i;
    return std::nullopt;
  }

  void on_step(const std_msgs::String::ConstPtr& msg) {
    Prompt p;
    try {
      const nlohmann::json j = nlohmann::json::parse(msg->data);
      p.acting = j.at("state").get<std::string>() == "step";
      if (p.acting) {
        const auto label = j.at("class").get<std::string>();
        const auto i = intention_of(label);
        if (!i) {
          ROS_ERROR("sharc_sim_node: the simulated operator cannot act '%s' (it acts accompany, opposite, "
                    "coinciding, coinciding_deviation): hands off",
                    label.c_str());
          p.acting = false;
        } else {
          p.intention = *i;
          const auto& g = j.at("target_position");
          p.target_base = Vec3(g.at(0).get<double>(), g.at(1).get<double>(), g.at(2).get<double>());
          if (j.contains("change_to")) {
            const auto to = intention_of(j.at("change_to").get<std::string>());
            if (to) {
              p.change = true;
              p.change_to = *to;
              p.change_after = j.at("change_after").get<double>();
            }
          }
        }
      }
    } catch (const nlohmann::json::exception& e) {
      ROS_ERROR("sharc_sim_node: unreadable recording step '%s': %s", msg->data.c_str(), e.what());
      return;
    }
    in_.back() = p;
    in_.commit();
  }

  ros::Subscriber step_sub_;
  ros::Publisher change_pub_;
  TripleBuffer<Prompt> in_;  // spinner -> physics
  std::atomic<int> press_{-1};  // physics -> publisher: the class marked, -1 none

  // The physics thread's.
  Segment path_{};
  double start_t_ = 0.0;
  bool changed_ = false;
  bool acting_ = false;
};

}  // namespace sharc::ros1
