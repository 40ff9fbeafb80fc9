//! sharc_node: the shared admittance controller behind iiwa_stack's Cartesian topics.
//!
//! Threads:
//!  - the ROS spinner (main thread): callbacks convert messages and hand them to the loop through
//!    wait-free triple buffers (one producer each: ros::spin() is single-threaded) and atomics;
//!  - the control loop: fixed rate on absolute deadlines, owns the Controller exclusively, reads the
//!    newest samples, runs update(), hands a fixed-size snapshot to the publisher. It never locks,
//!    allocates, looks up a parameter or touches a ROS message;
//!  - the publisher: wakes on each snapshot (semaphore), fills preallocated messages and publishes
//!    (roscpp serialises and may allocate, which is why this is not done in the loop).
//! Watchdog: the age of the newest wrench (and pose) goes to the core as Input::sample_age; beyond the
//! timeout the core holds (Status::StaleSensor: decelerates to rest and keeps the pose) and ~status
//! reports "watchdog": true.
//! Start-up gate: nothing is commanded before the controller has started from a valid pose and wrench
//! (control_cycle.hpp); the callbacks refuse samples in an unexpected frame, with unusable stamps (per
//! ros.stamp_policy) or values (non-finite, not a unit quaternion, out of reach), naming the field.
//! Logging: every kind of line goes through a FloodGate (at most one line per ros.log_period, floods
//! summarised).

#include "control_cycle.hpp"
#include "flood_gate.hpp"
#include "input_checks.hpp"
#include "live_reconfigure.hpp"
#include "target_services.hpp"
#include "io/config_yaml.hpp"
#include "io/error.hpp"
#include "io/model_json.hpp"
#include "messages.hpp"
#include "recorder.hpp"
#include "ros_config.hpp"
#include "rt_loop.hpp"
#include "snapshot.hpp"
#include "triple_buffer.hpp"

#include "sharc/config_error.hpp"
#include "sharc/controller.hpp"

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/Int32.h>
#include <std_msgs/String.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/MarkerArray.h>

#include <array>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

namespace sharc::ros1 {
namespace {

class SharcNode {
 public:
  SharcNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const ControllerConfig& config, const RosConfig& ros_cfg,
            std::optional<MlpModel> model, const std::string& model_path, const std::string& targets_file)
      : ros_cfg_(ros_cfg),
        checks_(input_checks(ros_cfg, config)),
        period_s_(config.period),
        watchdog_s_(watchdog_timeout(config)),
        max_candidates_(kMaxCandidates),
        cycle_(config, model, ros_cfg.stamp_policy),
        markers_(ros_cfg.frame_id, 3.0 / ros_cfg.marker_rate) {
    if (model) status_ctx_.class_names = model->class_names;
    status_ctx_.watchdog_timeout_s = watchdog_s_;
    status_ctx_.release_force_N = config.safety.release_force;
    status_ctx_.release_time_s = config.safety.release_time;
    status_ctx_.force_limit_N = config.safety.force_limit;
    status_ctx_.tracking_error_limit_m = config.safety.tracking_error_limit;
    status_ctx_.tare_samples = config.wrench.tare_samples;
    status_ctx_.stamps = ros_cfg.stamp_policy;
    class_label_ = join_names(status_ctx_.class_names);
    for (auto& g : pose_gates_) g = FloodGate(ros_cfg.log_period);
    for (auto& g : wrench_gates_) g = FloodGate(ros_cfg.log_period);
    request_gate_ = FloodGate(ros_cfg.log_period);

    const auto hints = ros::TransportHints().tcpNoDelay();
    const std::string ns = ros_cfg.robot_namespace;
    pose_sub_ = nh.subscribe(resolve_topic(ns, ros_cfg.state_pose_topic), 1, &SharcNode::on_pose, this, hints);
    wrench_sub_ = nh.subscribe(resolve_topic(ns, ros_cfg.state_wrench_topic), 1, &SharcNode::on_wrench, this, hints);
    candidates_sub_ = pnh.subscribe("candidates", 1, &SharcNode::on_candidates, this);
    select_sub_ = pnh.subscribe("select_target", 1, &SharcNode::on_select, this);
    shared_srv_ = pnh.advertiseService("set_shared", &SharcNode::on_set_shared, this);
    tare_srv_ = pnh.advertiseService("tare", &SharcNode::on_tare, this);
    // Live parameters (dynamic_reconfigure) and the learned targets' services: live_reconfigure.hpp,
    // target_services.hpp. Both run on the spinner thread; the counts go to ~status with NodeStats.
    live_ = std::make_unique<LiveReconfigure>(pnh, cycle_, [this](const LiveStats& s) {
      node_stats_.live = s;
      node_stats_out_.write(node_stats_);
    });
    target_services_ = std::make_unique<TargetServices>(pnh, cycle_, config, targets_file, period_s_);
    // The callbacks' flood summaries, on the spinner thread that owns their gates.
    flush_timer_ = nh.createWallTimer(ros::WallDuration(ros_cfg.log_period / 4.0), &SharcNode::flush_input_logs, this);

    command_pub_ = nh.advertise<geometry_msgs::PoseStamped>(resolve_topic(ns, ros_cfg.command_pose_topic), 10);
    status_pub_ = pnh.advertise<std_msgs::String>("status", 10);
    posteriors_pub_ = pnh.advertise<std_msgs::Float64MultiArray>("posteriors", 10);
    force_pub_ = pnh.advertise<geometry_msgs::Vector3Stamped>("force", 10);
    selected_pub_ = pnh.advertise<std_msgs::Int32>("selected_target", 10, /*latch=*/true);
    markers_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 2);

    // Messages are built once; the publisher only overwrites numbers.
    command_msg_.header.frame_id = ros_cfg.frame_id;
    force_msg_.header.frame_id = ros_cfg.frame_id;
    status_msg_.data.reserve(16384);
    // The guided recorder, with ~record_protocol (recorder.hpp).
    recorder_ = Recorder::make(pnh, config, ros_cfg.rate, ros_cfg.frame_id, model_path,
                               {[this](int k) { cycle_.select_request.store(k); },
                                [this] { return started_.load(std::memory_order_relaxed); }});

    auto frame = [](const std::string& f) { return f.empty() ? std::string("any frame") : "'" + f + "'"; };
    ROS_INFO("sharc_node: %.1f Hz, watchdog %.3f s, %zu candidates, %s; state %s (%s) + %s (%s) -> command %s; "
             "ages from %s",
             ros_cfg.rate, watchdog_s_, cycle_.controller().candidates().size(),
             model ? "intention model loaded" : "NO model (targets only via ~select_target)",
             pose_sub_.getTopic().c_str(), frame(checks_.pose_frame).c_str(), wrench_sub_.getTopic().c_str(),
             frame(checks_.wrench_frame).c_str(), command_pub_.getTopic().c_str(),
             ros_cfg.stamp_policy == StampPolicy::Sensor ? "header stamps" : "arrival times");
  }

  ~SharcNode() { stop(); }

  void start() {
    threads_.start([this] { control_loop(); }, [this] { publish_loop(); });
  }
  void stop() { threads_.stop(); }

  [[nodiscard]] bool failed() const noexcept { return failed_.load(); }

 private:
  // One gate per kind of refusal (by FaultKind), then one per kind of stamp warning (by StampVerdict).
  static constexpr std::size_t kNumGates = kNumFaultKinds + kNumStampVerdicts;
  using Gates = std::array<FloodGate, kNumGates>;
  using Texts = std::array<std::string, kNumGates>;
  static constexpr std::size_t stamp_gate(StampVerdict v) { return kNumFaultKinds + static_cast<std::size_t>(v); }
  static constexpr bool is_stamp_gate(std::size_t k) { return k >= kNumFaultKinds; }

  // ---- ROS callbacks (the spinner thread: sole producer of each buffer) ---------------------------
  void on_pose(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    // Both clocks first: the loop takes its time after the sample, so the age is never negative.
    const std::int64_t arrival_ns = monotonic_ns();
    const std::int64_t arrival_wall_ns = wall_ns();
    const Pose pose = pose_from_msg(msg->pose);
    const auto stamp_ns = static_cast<std::int64_t>(msg->header.stamp.toNSec());
    const Verdict v = check_pose_message(msg->header.frame_id, stamp_ns, arrival_wall_ns, pose_stamp_ns_, pose, checks_);
    if (stamp_ns != 0) pose_stamp_ns_ = stamp_ns;
    PoseSample& s = cycle_.pose_in.back();
    s.pose_base = pose;
    s.info = SampleInfo{arrival_ns, v.lag_ns, true, v.refused != FaultKind::None ? v.text : FaultText{}};
    cycle_.pose_in.commit();
    account("pose", v, node_stats_.pose, pose_gates_, pose_texts_, arrival_ns);
  }
  void on_wrench(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    const std::int64_t arrival_ns = monotonic_ns();
    const std::int64_t arrival_wall_ns = wall_ns();
    const Wrench wrench = wrench_from_msg(msg->wrench);
    const auto stamp_ns = static_cast<std::int64_t>(msg->header.stamp.toNSec());
    const Verdict v =
        check_wrench_message(msg->header.frame_id, stamp_ns, arrival_wall_ns, wrench_stamp_ns_, wrench, checks_);
    if (stamp_ns != 0) wrench_stamp_ns_ = stamp_ns;
    WrenchSample& s = cycle_.wrench_in.back();
    s.wrench_sensor = wrench;
    s.info = SampleInfo{arrival_ns, v.lag_ns, true, v.refused != FaultKind::None ? v.text : FaultText{}};
    cycle_.wrench_in.commit();
    account("wrench", v, node_stats_.wrench, wrench_gates_, wrench_texts_, arrival_ns);
  }
  // Counts a state message and logs its refusal or stamp warning, throttled per kind.
  void account(const char* stream, const Verdict& v, StreamStats& stats, Gates& gates, Texts& texts,
               std::int64_t now_ns) {
    ++stats.received;
    ++stats.stamp_counts[static_cast<std::size_t>(v.stamp)];
    stats.last_lag_s = ns_to_s(v.lag_ns);
    if (v.refused != FaultKind::None) {
      ++stats.refused;
      const auto k = static_cast<std::size_t>(v.refused);
      texts[k] = view(v.text);
      if (gates[k].admit(now_ns))
        ROS_WARN("%s refused: %s (%s)", stream, texts[k].c_str(),
                 started_.load(std::memory_order_relaxed) ? "holding" : "not commanding");
    } else if (v.stamp != StampVerdict::Ok) {
      const std::size_t k = stamp_gate(v.stamp);
      texts[k] = view(v.text);
      if (gates[k].admit(now_ns)) ROS_WARN("%s", texts[k].c_str());
    }
    node_stats_out_.write(node_stats_);
  }
  void flush_input_logs(const ros::WallTimerEvent&) {
    const std::int64_t now = monotonic_ns();
    auto flush = [&](const char* stream, Gates& gates, Texts& texts) {
      for (std::size_t k = 0; k < gates.size(); ++k) {
        double window = 0.0;
        if (const std::uint64_t n = gates[k].summary(now, window); n > 0) {
          if (is_stamp_gate(k))
            ROS_WARN("%s: %llu more stamp warnings in the last %.1f s (last: %s)", stream,
                     static_cast<unsigned long long>(n), window, texts[k].c_str());
          else
            ROS_WARN("%s refused %llu more times in the last %.1f s (last: %s)", stream,
                     static_cast<unsigned long long>(n), window, texts[k].c_str());
        }
      }
    };
    flush("pose", pose_gates_, pose_texts_);
    flush("wrench", wrench_gates_, wrench_texts_);
    double window = 0.0;
    if (const std::uint64_t n = request_gate_.summary(now, window); n > 0)
      ROS_WARN("%llu more requests refused in the last %.1f s (last: %s)", static_cast<unsigned long long>(n),
               window, request_text_.c_str());
  }
  void refuse_request(const std::string& why) {
    ++node_stats_.requests_refused;
    request_text_ = why;
    std::snprintf(node_stats_.last_refused.data(), node_stats_.last_refused.size(), "%s", why.c_str());
    node_stats_out_.write(node_stats_);
    if (request_gate_.admit(monotonic_ns())) ROS_WARN("%s", why.c_str());
  }
  void on_candidates(const geometry_msgs::PoseArray::ConstPtr& msg) {
    if (msg->header.frame_id != ros_cfg_.frame_id) {
      refuse_request("~candidates refused: frame '" + msg->header.frame_id + "', expected '" + ros_cfg_.frame_id +
                     "' (ros.frame_id; the node does no tf)");
      return;
    }
    std::string why;
    if (!candidates_from_msg(*msg, max_candidates_, cycle_.candidates_in.back(), why)) {
      refuse_request("~candidates refused: " + why);
      return;
    }
    cycle_.candidates_in.commit();  // the loop may still refuse it: then it logs that, else "accepted"
  }
  void on_select(const std_msgs::Int32::ConstPtr& msg) {
    if (msg->data < -1) {
      refuse_request("~select_target " + std::to_string(msg->data) + " refused: not a candidate index (-1 clears)");
      return;
    }
    cycle_.select_request.store(msg->data);
  }
  bool on_set_shared(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    cycle_.shared_request.store(req.data ? 1 : 0);
    res.success = true;
    res.message = req.data ? "shared mode requested" : "passive mode requested";
    return true;
  }
  bool on_tare(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    // Asks the loop and waits for its answer (a few cycles at most), so the caller learns a refusal.
    const std::uint32_t seq = ++tare_seq_;
    cycle_.tare_request.store(seq, std::memory_order_release);
    const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(std::max(0.05, 5.0 * period_s_) * 1e9);
    while (cycle_.tare_reply_seq.load(std::memory_order_acquire) != seq) {
      if (monotonic_ns() > deadline) {
        res.success = false;
        res.message = "no answer from the control loop";
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    char buf[256];
    switch (cycle_.tare_reply.load(std::memory_order_relaxed)) {
      case TareReply::Accepted:
        res.success = true;
        std::snprintf(buf, sizeof buf,
                      "taring over the next %d samples (holding), then the release check: |force| <= %g N for %g s",
                      status_ctx_.tare_samples, status_ctx_.release_force_N, status_ctx_.release_time_s);
        break;
      case TareReply::RefusedForce:
        res.success = false;
        std::snprintf(buf, sizeof buf,
                      "refused: the measured force %.2f N is above safety.release_force %g N (a tare under a push "
                      "makes the push the new zero): let go first",
                      cycle_.tare_reply_force_N.load(std::memory_order_relaxed), status_ctx_.release_force_N);
        break;
      case TareReply::RefusedNotCommanding:
        res.success = false;
        std::snprintf(buf, sizeof buf, "refused: the controller has not started (no valid pose and wrench yet)");
        break;
    }
    res.message = buf;
    return true;
  }

  // ---- the control loop ------------------------------------------------------------------------------
  void control_loop() {
    if (ros_cfg_.rt_priority > 0) {
      // Logging here is before the first deadline, so its allocations do not matter.
      const std::string err = make_thread_realtime(ros_cfg_.rt_priority);
      if (!err.empty()) {
        if (ros_cfg_.require_rt) {
          ROS_FATAL("sharc_node: real-time scheduling required but refused: %s", err.c_str());
          failed_.store(true);
          ros::requestShutdown();
          return;
        }
        ROS_WARN("sharc_node: running without real-time scheduling: %s", err.c_str());
      }
    }
    PeriodicClock clock(period_s_);
    LoopStats stats{};
    std::int64_t last_ns = monotonic_ns();
    clock.start();
    // The cycle's time is read after its samples are taken (control_cycle.hpp): both clocks together.
    const auto now = [] { return CycleTime{monotonic_ns(), wall_ns()}; };
    while (!threads_.stopping()) {
      stats.missed_deadlines += clock.wait();
      const std::int64_t wake_ns = monotonic_ns();
      stats.dt_ns = wake_ns - last_ns;
      last_ns = wake_ns;
      stats.lateness_ns = clock.lateness_ns();
      stats.max_lateness_ns = std::max(stats.max_lateness_ns, stats.lateness_ns);
      const CycleSnapshot& snap = cycle_.step(now, stats);
      started_.store(snap.commanding, std::memory_order_relaxed);
      if (recorder_) recorder_->tap().on_cycle(snap, cycle_.controller().operator_wrench_base());
      outbox_.write(snap);
      threads_.notify();  // never blocks
    }
  }

  // ---- the publisher ---------------------------------------------------------------------------------
  void publish_loop() {
    // Below the loop but above ordinary threads, so a busy machine delays commands less; this thread
    // allocates (roscpp), which is fine for a priority but is why it is not the loop itself.
    if (ros_cfg_.rt_priority > 1) {
      const std::string err = make_thread_realtime(std::max(1, ros_cfg_.rt_priority - 10), false);
      if (!err.empty()) ROS_WARN("sharc_node: publisher thread at normal priority: %s", err.c_str());
    }
    const ros::WallDuration status_period(1.0 / ros_cfg_.status_rate);
    const ros::WallDuration marker_period(1.0 / ros_cfg_.marker_rate);
    ros::WallTime last_status, last_markers;
    CycleSnapshot previous{};
    EventLog events(ros_cfg_.log_period);
    bool first = true;
    while (!threads_.stopping()) {
      const bool woken = threads_.wait_for(100'000'000);  // 0.1 s: log summaries flush while idle
      const std::int64_t now_ns = monotonic_ns();
      events.flush(now_ns, outbox_.front());
      if (!woken || !outbox_.update()) continue;
      const CycleSnapshot& snap = outbox_.front();
      node_stats_out_.update();
      ros::Time stamp;
      stamp.fromNSec(static_cast<std::uint64_t>(snap.stamp_wall_ns));

      // The start-up gate: nothing before the controller has started from a valid state.
      if (snap.commanding) {
        command_msg_.header.stamp = stamp;
        pose_to_msg(snap.pose_command, command_msg_.pose);
        command_pub_.publish(command_msg_);
      }

      const bool changed = first || snap.status != previous.status || snap.mode != previous.mode ||
                           snap.behaviour != previous.behaviour || snap.watchdog != previous.watchdog ||
                           snap.selected_target != previous.selected_target ||
                           snap.last_reached_target != previous.last_reached_target ||
                           snap.shared_enabled != previous.shared_enabled || snap.commanding != previous.commanding ||
                           snap.controller_ran != previous.controller_ran || snap.latch != previous.latch ||
                           snap.waiting_for != previous.waiting_for;
      const ros::WallTime now = ros::WallTime::now();
      if (changed || now - last_status >= status_period) {
        last_status = now;
        write_status_json(snap, status_ctx_, node_stats_out_.front(), status_msg_.data);
        status_pub_.publish(status_msg_);
        posteriors_to_msg(snap, class_label_, posteriors_msg_);
        posteriors_pub_.publish(posteriors_msg_);
        // The force as measured, also while holding (the force acted on is in ~status "force").
        force_msg_.header.stamp = stamp;
        force_msg_.vector.x = snap.force_measured_base.x();
        force_msg_.vector.y = snap.force_measured_base.y();
        force_msg_.vector.z = snap.force_measured_base.z();
        force_pub_.publish(force_msg_);
        if (first || snap.selected_target != previous.selected_target) {
          selected_msg_.data = snap.selected_target;
          selected_pub_.publish(selected_msg_);
        }
      }
      events.log(snap, previous, first, now_ns, status_ctx_);
      if (now - last_markers >= marker_period) {
        last_markers = now;
        markers_pub_.publish(markers_.build(snap, stamp));
      }
      previous = snap;
      first = false;
    }
  }

  //! The publisher's log lines: state changes at INFO, refusals and the watchdog at WARN, each kind
  //! through its own FloodGate.
  class EventLog {
   public:
    explicit EventLog(double period_s) : transitions_(period_s), watchdog_(period_s), refused_(period_s),
                                         accepted_(period_s) {}

    void log(const CycleSnapshot& s, const CycleSnapshot& p, bool first, std::int64_t now_ns,
             const StatusContext& ctx) {
      if (first) ROS_INFO("waiting for %s: not commanding", waiting_for(s).c_str());
      if (s.commanding && (first || !p.commanding)) {
        const Vec3& x = s.pose_command.position;
        ROS_INFO("commanding from the measured pose (%.4f, %.4f, %.4f) m; status %s", x.x(), x.y(), x.z(),
                 std::string(to_string(s.status)).c_str());
      } else if (!s.commanding && !first && s.waiting_for != p.waiting_for) {
        if (transitions_.admit(now_ns)) ROS_INFO("waiting for %s: not commanding", waiting_for(s).c_str());
      }
      if (s.watchdog && !p.watchdog && s.controller_ran) {
        const double age = std::max(s.wrench_age_s, s.pose_age_s);
        if (watchdog_.admit(now_ns))
          ROS_WARN("watchdog: newest %s sample %.3f s old (timeout %.3f s): %s",
                   s.wrench_age_s >= s.pose_age_s ? "wrench" : "pose", age, ctx.watchdog_timeout_s,
                   s.commanding ? "holding the pose" : "not commanding");
      }
      const bool transition = s.controller_ran &&
                              (!p.controller_ran || s.status != p.status || s.mode != p.mode || s.latch != p.latch ||
                               s.selected_target != p.selected_target || s.shared_enabled != p.shared_enabled);
      if (transition) {
        last_state_ = state_line(s, ctx);
        if (transitions_.admit(now_ns)) ROS_INFO("%s", last_state_.c_str());
      }
      if (s.rejected_requests > p.rejected_requests) {
        last_refused_ = describe(s.last_refused);
        if (refused_.admit(now_ns)) ROS_WARN("%s", last_refused_.c_str());
      }
      if (s.candidate_sets_accepted > p.candidate_sets_accepted) {
        last_accepted_ = "~candidates: " + std::to_string(s.num_candidates) + " targets accepted";
        if (accepted_.admit(now_ns)) ROS_INFO("%s", last_accepted_.c_str());
      }
    }

    //! Summaries of what the gates held back; `s` is the newest snapshot (the state "now").
    void flush(std::int64_t now_ns, const CycleSnapshot& s) {
      double w = 0.0;
      if (const std::uint64_t n = transitions_.summary(now_ns, w); n > 0)
        ROS_INFO("state changed %llu more times in the last %.1f s; now: %s", static_cast<unsigned long long>(n), w,
                 s.controller_ran ? std::string(to_string(s.status)).c_str() : "waiting");
      if (const std::uint64_t n = watchdog_.summary(now_ns, w); n > 0)
        ROS_WARN("watchdog tripped %llu more times in the last %.1f s", static_cast<unsigned long long>(n), w);
      if (const std::uint64_t n = refused_.summary(now_ns, w); n > 0)
        ROS_WARN("%llu more requests refused in the last %.1f s (last: %s)", static_cast<unsigned long long>(n), w,
                 last_refused_.c_str());
      if (const std::uint64_t n = accepted_.summary(now_ns, w); n > 0)
        ROS_INFO("%llu more candidate sets accepted in the last %.1f s (last: %s)", static_cast<unsigned long long>(n),
                 w, last_accepted_.c_str());
    }

   private:
    static std::string state_line(const CycleSnapshot& s, const StatusContext& ctx) {
      std::string line = "status " + std::string(to_string(s.status)) + ", mode " + std::string(to_string(s.mode)) +
                         ", " + (s.shared_enabled ? "shared" : "passive") + ", selected target " +
                         std::to_string(s.selected_target);
      if (s.status != Status::Ok && s.commanding)
        line += ": holding for " + hold_cause(s, ctx) + "; releases when " + releases_when(s, ctx);
      return line;
    }

    FloodGate transitions_, watchdog_, refused_, accepted_;
    std::string last_state_, last_refused_, last_accepted_;
  };

  RosConfig ros_cfg_;
  InputChecks checks_;
  double period_s_;
  double watchdog_s_;
  std::size_t max_candidates_;
  ControlCycle cycle_;  // its step() and the Controller inside: the control loop thread only
  StatusContext status_ctx_;
  std::string class_label_;

  // The spinner thread's: stamps seen, counts, log gates.
  std::int64_t pose_stamp_ns_ = 0, wrench_stamp_ns_ = 0;
  NodeStats node_stats_{};
  Gates pose_gates_{}, wrench_gates_{};
  Texts pose_texts_{}, wrench_texts_{};
  FloodGate request_gate_;
  std::string request_text_;
  std::uint32_t tare_seq_ = 0;
  TripleBuffer<NodeStats> node_stats_out_;  // spinner -> publisher
  std::atomic<bool> started_{false};        // loop -> spinner (log wording only)

  TripleBuffer<CycleSnapshot> outbox_;
  std::unique_ptr<LiveReconfigure> live_;
  std::unique_ptr<TargetServices> target_services_;
  std::atomic<bool> failed_{false};
  LoopThreads threads_;  // control_loop() and publish_loop()

  ros::Subscriber pose_sub_, wrench_sub_, candidates_sub_, select_sub_;
  ros::ServiceServer shared_srv_, tare_srv_;
  ros::WallTimer flush_timer_;
  ros::Publisher command_pub_, status_pub_, posteriors_pub_, force_pub_, selected_pub_, markers_pub_;
  geometry_msgs::PoseStamped command_msg_;
  geometry_msgs::Vector3Stamped force_msg_;
  std_msgs::String status_msg_;
  std_msgs::Float64MultiArray posteriors_msg_;
  std_msgs::Int32 selected_msg_;
  MarkerBuilder markers_;
  std::unique_ptr<Recorder> recorder_;  // after everything it refers to; destroyed after the loop stops
};

}  // namespace
}  // namespace sharc::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "sharc");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  using namespace sharc;
  std::string config_path, overlay_path, model_path;
  pnh.param<std::string>("config", config_path, SHARC_ROS_DEFAULT_CONFIG);
  pnh.param<std::string>("overlay", overlay_path, "");
  pnh.param<std::string>("model", model_path, "");

  std::unique_ptr<ros1::SharcNode> node;
  try {
    io::ConfigDocument doc = io::load_yaml(config_path);
    if (!overlay_path.empty()) doc = ros1::merge_overlay(doc, io::load_yaml(overlay_path));
    const ros1::RosConfig ros_cfg = ros1::ros_config(doc);
    ControllerConfig config = io::controller_config(doc);
    ros1::apply_ros_config(ros_cfg, config);
    const std::string targets_file = ros1::load_targets_file(pnh, config);
    ros1::Recorder::adjust(pnh, config);
    std::optional<MlpModel> model;
    if (!model_path.empty()) model = io::load_model(model_path).model;
    node = std::make_unique<ros1::SharcNode>(nh, pnh, config, ros_cfg, std::move(model), model_path, targets_file);
  } catch (const io::InputError& e) {
    ROS_FATAL("sharc_node: %s", e.what());
    return 2;
  } catch (const ConfigError& e) {
    ROS_FATAL("sharc_node: configuration %s", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    ROS_FATAL("sharc_node: %s", e.what());
    return 2;
  }
  node->start();
  ros::spin();
  node->stop();
  return node->failed() ? 1 : 0;
}
