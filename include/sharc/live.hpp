#pragma once
//! Live parameters: the fixed-size part of the configuration that may change while the controller
//! runs (the feel: M, D and the variable laws' gains, the classifier's and the belief's thresholds, the
//! speed and acceleration limits, shared/passive). Declared once, in SHARC_LIVE_PARAMETERS; the Python,
//! web and ROS adapters visit it. A change is validated off the control thread by the YAML's own rules
//! (applied to a copy of the whole configuration) and handed to the loop through a single-slot mailbox
//! that the control thread reads without a lock or an allocation.

#include "sharc/parameters.hpp"

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

namespace sharc {

struct ControllerConfig;

// member, type, section of ControllerConfig, field in that section (the YAML key is "section.field")
#define SHARC_LIVE_PARAMETERS(P)                                     \
  P(mass, Vec3, admittance, mass)                                          \
  P(damping, Vec3, admittance, damping)                                    \
  P(duchaine_alpha, double, admittance.duchaine, alpha)                      \
  P(duchaine_damping_min, double, admittance.duchaine, damping_min)          \
  P(duchaine_damping_max, double, admittance.duchaine, damping_max)          \
  P(lecours_alpha, double, admittance.lecours, alpha)                        \
  P(lecours_damping_min, double, admittance.lecours, damping_min)            \
  P(lecours_damping_max, double, admittance.lecours, damping_max)            \
  P(posterior_time_constant, double, intention, posterior_time_constant)     \
  P(decision_margin, double, intention, decision_margin)                     \
  P(no_contact_time, double, intention, no_contact_time)                     \
  P(decision_time, double, targets, decision_time)                           \
  P(belief_select, double, targets, belief_select)                           \
  P(belief_switch, double, targets, belief_switch)                           \
  P(belief_release, double, targets, belief_release)                         \
  P(max_velocity, double, safety, max_velocity)                              \
  P(max_acceleration, double, safety, max_acceleration)                      \
  P(shared, bool, shared, enabled)

//! The values of the live subset: fixed-size, the loop copies it without allocating.
struct LiveParameters {
#define SHARC_LIVE_FIELD(member, type, section, field) type member{};
  SHARC_LIVE_PARAMETERS(SHARC_LIVE_FIELD)
#undef SHARC_LIVE_FIELD

  //! The live part of `config`.
  [[nodiscard]] static LiveParameters of(const ControllerConfig& config);
  //! Writes these values into `config`.
  void apply_to(ControllerConfig& config) const;

  //! The YAML key of the member named `member` ("damping" -> "admittance.damping", "shared" ->
  //! "shared.enabled"), or "" if there is none: the adapters' keyword names.
  [[nodiscard]] static std::string_view key_of(std::string_view member) noexcept {
#define SHARC_LIVE_KEY(member_, type, section, field) \
  if (member == #member_) return #section "." #field;
    SHARC_LIVE_PARAMETERS(SHARC_LIVE_KEY)
#undef SHARC_LIVE_KEY
    return {};
  }

  //! visitor(std::string_view name, T& value) for every live parameter; name is the YAML key
  //! ("admittance.damping", "shared.enabled").
  template <class Self, class Visitor>
  static void visit(Self& self, Visitor&& visitor) {
#define SHARC_LIVE_VISIT(member, type, section, field) visitor(std::string_view(#section "." #field), self.member);
    SHARC_LIVE_PARAMETERS(SHARC_LIVE_VISIT)
#undef SHARC_LIVE_VISIT
  }
};

//! `next` against the rules of the YAML: applied to a copy of `base` (the configuration the controller
//! was built from), that copy must pass ControllerConfig::validate, including the cross-field checks
//! (D tau / M < 1 at the running period, the variable laws' clamps, the tank). The start-up speed and
//! acceleration limits are the safety bounds: a live value may lower them, not raise them. Returns ""
//! or the message naming the field ("admittance.damping[0]: must be >= 0 [N s/m]"). Allocates: call it
//! off the control thread.
[[nodiscard]] std::string check_live(const ControllerConfig& base, const LiveParameters& next);

//! Sets the live parameter `name` (a YAML key, "admittance.damping" or "admittance.damping[1]" for
//! one axis) of `live` from `value`; "" on success, else the message naming the field. Values of
//! another type than the parameter's are refused with the type expected.
[[nodiscard]] std::string set_live_value(LiveParameters& live, std::string_view name, double value);
[[nodiscard]] std::string set_live_value(LiveParameters& live, std::string_view name, const Vec3& value);
[[nodiscard]] std::string set_live_value(LiveParameters& live, std::string_view name, bool value);

//! Single-slot mailbox between one staging thread (any number of callers, serialised by a mutex) and
//! the control thread, which only ever tries to take the slot: a compare-exchange and a copy of a
//! fixed-size value, never a wait or an allocation.
class LiveMailbox {
 public:
  explicit LiveMailbox(const LiveParameters& accepted) : accepted_(accepted) {}

  //! Staging side: `change` edits a copy of the last accepted values; the result is checked against
  //! `base` (check_live) and, if it passes, posted for the next cycle. Returns "" or the refusal; a
  //! refused change posts nothing and leaves the accepted values as they were.
  template <class Change>
  std::string stage(const ControllerConfig& base, Change&& change) {
    const std::lock_guard<std::mutex> lock(mutex_);
    LiveParameters next = accepted_;
    std::string error = change(next);
    if (error.empty()) error = check_live(base, next);
    if (!error.empty()) return error;
    accepted_ = next;
    post(next);
    return {};
  }
  //! The last accepted values (in force from the next cycle on; M and D may still be on their way).
  [[nodiscard]] LiveParameters accepted() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return accepted_;
  }
  //! A mailbox with the same accepted values and the same change posted, if one is (for a copy of the
  //! controller).
  [[nodiscard]] std::unique_ptr<LiveMailbox> clone() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto box = std::make_unique<LiveMailbox>(accepted_);
    if (state_.load(std::memory_order_acquire) == kFull) box->post(slot_);
    return box;
  }
  //! Control side: whether a posted change waits (it may still be being written).
  [[nodiscard]] bool pending() const noexcept { return state_.load(std::memory_order_relaxed) == kFull; }
  //! Control side: takes a posted change into `out`; false if there is none (or the slot is being
  //! written this instant: the change is then taken next cycle).
  bool take(LiveParameters& out) noexcept {
    if (!pending()) return false;  // the usual case, without the locked compare-exchange
    int full = kFull;
    if (!state_.compare_exchange_strong(full, kReading, std::memory_order_acquire)) return false;
    out = slot_;
    state_.store(kEmpty, std::memory_order_release);
    return true;
  }

 private:
  static constexpr int kEmpty = 0, kWriting = 1, kFull = 2, kReading = 3;
  void post(const LiveParameters& next) noexcept;

  mutable std::mutex mutex_;  //!< staging side only
  LiveParameters accepted_;
  LiveParameters slot_{};
  std::atomic<int> state_{kEmpty};
};

}  // namespace sharc

namespace sharc {
//! Owns a LiveMailbox; a copy owns a clone (the atomic and the mutex are not copyable).
class LiveMailboxHandle {
 public:
  explicit LiveMailboxHandle(const LiveParameters& accepted) : box_(std::make_unique<LiveMailbox>(accepted)) {}
  LiveMailboxHandle(const LiveMailboxHandle& other) : box_(other.box_->clone()) {}
  LiveMailboxHandle& operator=(const LiveMailboxHandle& other) {
    if (this != &other) box_ = other.box_->clone();
    return *this;
  }
  LiveMailboxHandle(LiveMailboxHandle&&) noexcept = default;
  LiveMailboxHandle& operator=(LiveMailboxHandle&&) noexcept = default;
  ~LiveMailboxHandle() = default;
  LiveMailbox& operator*() const noexcept { return *box_; }
  LiveMailbox* operator->() const noexcept { return box_.get(); }

 private:
  std::unique_ptr<LiveMailbox> box_;
};
}  // namespace sharc
