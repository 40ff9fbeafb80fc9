#include "live_reconfigure.hpp"

#include "live_names.hpp"

#include <dynamic_reconfigure/config_tools.h>

#include <cstdio>
#include <type_traits>

namespace sharc::ros1 {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
std::string text_of(double v) { return number(v); }
std::string text_of(bool v) { return v ? "true" : "false"; }

//! The changes from `before` to `after` in words, by the core's names.
std::string changes(const LiveParameters& before, const LiveParameters& after) {
  std::string out;
  visit_reconfigure(before, [&](const std::string& name, const std::string& key, const auto& old_value) {
    visit_reconfigure(after, [&](const std::string& other, const std::string&, const auto& new_value) {
      if (other != name) return;
      if constexpr (std::is_same_v<decltype(old_value), decltype(new_value)>) {
        if (old_value == new_value) return;
        if (!out.empty()) out += ", ";
        out += key + " " + text_of(old_value) + " -> " + text_of(new_value);
      }
    });
  });
  return out;
}

}  // namespace

LiveConfig to_reconfigure(const LiveParameters& live) {
  dynamic_reconfigure::Config msg;
  visit_reconfigure(live, [&](const std::string& name, const std::string&, const auto& value) {
    dynamic_reconfigure::ConfigTools::appendParameter(msg, name, value);
  });
  LiveConfig config = LiveConfig::__getDefault__();
  (void)config.__fromMessage__(msg);  // the same names: both come from SHARC_LIVE_PARAMETERS
  return config;
}

void from_reconfigure(const LiveConfig& config, LiveParameters& live) {
  dynamic_reconfigure::Config msg;
  config.__toMessage__(msg);
  visit_reconfigure(live, [&](const std::string& name, const std::string&, auto& value) {
    (void)dynamic_reconfigure::ConfigTools::getParameter(msg, name, value);
  });
}

LiveVerdict reconfigure(ControlCycle& cycle, LiveConfig& config) {
  const LiveParameters before = cycle.live_accepted();
  LiveParameters asked = before;
  from_reconfigure(config, asked);
  const std::string error = cycle.stage_live([&](LiveParameters& next) {
    next = asked;
    return std::string();
  });
  if (error.empty()) return {true, changes(before, asked)};
  config = to_reconfigure(before);
  return {false, error + " (asked: " + changes(before, asked) + ")"};
}

LiveReconfigure::LiveReconfigure(const ros::NodeHandle& pnh, ControlCycle& cycle, Report report)
    : cycle_(cycle), report_(std::move(report)), server_(mutex_, pnh) {
  // The server has read the parameter server by now; the YAML's values replace whatever it found
  // there, before the first callback (which setCallback() makes at once) can stage anything.
  LiveConfig in_force = to_reconfigure(cycle_.live_accepted());
  server_.updateConfig(in_force);
  server_.setCallback([this](LiveConfig& config, std::uint32_t level) { on_request(config, level); });
}

void LiveReconfigure::on_request(LiveConfig& config, std::uint32_t) {
  if (!started_) {  // setCallback()'s own call, with the values just set
    started_ = true;
    return;
  }
  const LiveVerdict verdict = reconfigure(cycle_, config);
  if (verdict.accepted) {
    ++stats_.accepted;
    if (!verdict.text.empty()) ROS_INFO("live parameters: %s (from the next cycle)", verdict.text.c_str());
  } else {
    ++stats_.refused;
    std::snprintf(stats_.last_refused.data(), stats_.last_refused.size(), "%s", verdict.text.c_str());
    ROS_WARN("live parameters refused: %s; the values in force are unchanged", verdict.text.c_str());
  }
  if (report_) report_(stats_);
}

}  // namespace sharc::ros1
