#include "target_services.hpp"

#include "io/atomic_file.hpp"
#include "io/error.hpp"
#include "io/learned_targets_file.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <span>

namespace sharc::ros1 {

namespace {
constexpr const char* kNoAnswer = "no answer from the control loop (is it running?)";
}

std::string load_targets_file(const ros::NodeHandle& pnh, ControllerConfig& config) {
  std::string path;
  pnh.param<std::string>("targets_file", path, "");
  if (path.empty() || !std::filesystem::exists(path)) return path;
  config.targets.learned = io::load_learned_targets(path);
  ROS_INFO("sharc_node: %zu learned places from %s (~targets_file)", config.targets.learned.size(), path.c_str());
  return path;
}

TargetServices::TargetServices(ros::NodeHandle& pnh, ControlCycle& cycle, const ControllerConfig& config,
                               std::string targets_file, double period_s)
    : cycle_(cycle),
      source_(config.targets.source),
      targets_file_(std::move(targets_file)),
      timeout_s_(std::max(0.2, 10.0 * period_s)) {
  teach_srv_ = pnh.advertiseService("teach_target", &TargetServices::on_teach, this);
  forget_srv_ = pnh.advertiseService("forget_targets", &TargetServices::on_forget, this);
  save_srv_ = pnh.advertiseService("save_targets", &TargetServices::on_save, this);
}

bool TargetServices::reply(std_srvs::Trigger::Response& res, bool success, const std::string& message,
                           const char* service) {
  res.success = success;
  res.message = message;
  if (success)
    ROS_INFO("~%s: %s", service, message.c_str());
  else
    ROS_WARN("~%s refused: %s", service, message.c_str());
  return true;
}

bool TargetServices::on_teach(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  TargetRequests& t = cycle_.targets;
  if (!t.teach.ask(timeout_s_)) return reply(res, false, kNoAnswer, "teach_target");
  const Vec3 x = t.taught;
  char buf[256];
  switch (static_cast<TargetReply>(t.teach.reply.load(std::memory_order_relaxed))) {
    case TargetReply::Done:
      std::snprintf(buf, sizeof buf, "learned place at (%.4f, %.4f, %.4f) m, a candidate now (learned candidates: %zu)",
                    x.x(), x.y(), x.z(), t.learned_candidates);
      return reply(res, true, buf, "teach_target");
    case TargetReply::GivenOnly:
      return reply(res, false,
                   "targets.source is given: a learned place would never be a candidate (set targets.source: both "
                   "or learned)",
                   "teach_target");
    case TargetReply::NoPose:
      return reply(res, false, "no valid measured pose yet (the controller has not started)", "teach_target");
    case TargetReply::Refused:
      std::snprintf(buf, sizeof buf, "the controller refused the position (%g, %g, %g) m", x.x(), x.y(), x.z());
      return reply(res, false, buf, "teach_target");
  }
  return reply(res, false, "unknown answer from the control loop", "teach_target");
}

bool TargetServices::on_forget(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  TargetRequests& t = cycle_.targets;
  if (!t.forget.ask(timeout_s_)) return reply(res, false, kNoAnswer, "forget_targets");
  const int forgotten = t.forget.reply.load(std::memory_order_relaxed);
  return reply(res, true, "forgot " + std::to_string(forgotten) + " learned places", "forget_targets");
}

bool TargetServices::on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (targets_file_.empty())
    return reply(res, false, "no ~targets_file parameter: nowhere to save (set it to a YAML path)", "save_targets");
  TargetRequests& t = cycle_.targets;
  if (!t.save.ask(timeout_s_)) return reply(res, false, kNoAnswer, "save_targets");
  const std::span<const LearnedPlace> places(t.saved.places.data(), t.saved.count);
  try {
    io::write_file_atomically(targets_file_,
                              io::learned_targets_yaml(places, source_ == TargetSource::Given ? TargetSource::Learned : source_,
                                                       "learned places saved by sharc_node (~save_targets)"));
  } catch (const std::exception& e) {  // io::InputError, or the file system's own
    return reply(res, false, e.what(), "save_targets");
  }
  return reply(res, true, std::to_string(places.size()) + " learned places written to " + targets_file_, "save_targets");
}

}  // namespace sharc::ros1
