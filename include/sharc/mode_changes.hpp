#pragma once
//! Why the controller's mode changed. Every change of Output::mode between consecutive cycles is
//! attributed to the event that caused it, from the outputs alone (what a recorder of `Output` sees):
//! the case study's summary and `sharc replay` report them per minute and per cause.

#include "sharc/controller.hpp"

#include <array>
#include <cstdint>
#include <string_view>

namespace sharc {

// name, description; in the order the attribution tries them.
#define SHARC_MODE_CHANGE_CAUSES(C)                                                          \
  C(hold, "a safety hold began or ended (status not Ok)")                                   \
  C(tank, "the energy tank emptied or refilled")                                            \
  C(selection, "a target was selected, or another replaced it")                             \
  C(reach, "the selected target was reached")                                               \
  C(restart, "a persistent Opposite dropped the target (Sec. 6)")                           \
  C(override, "the operator kept the guidance yielded: the target was dropped")             \
  C(release, "belief rule: the selected target lost the operator's belief")                 \
  C(behaviour, "the class on the executed path changed (Alg. 1: Active, Guiding, Passive)") \
  C(other, "anything else: shared control switched, a target dropped on request")

enum class ModeChangeCause : std::uint8_t {
#define SHARC_MODE_CHANGE_ENUM(name, doc) name,
  SHARC_MODE_CHANGE_CAUSES(SHARC_MODE_CHANGE_ENUM)
#undef SHARC_MODE_CHANGE_ENUM
};
inline constexpr std::size_t kModeChangeCauses = 0
#define SHARC_MODE_CHANGE_COUNT(name, doc) +1
    SHARC_MODE_CHANGE_CAUSES(SHARC_MODE_CHANGE_COUNT)
#undef SHARC_MODE_CHANGE_COUNT
    ;
[[nodiscard]] std::string_view to_string(ModeChangeCause cause) noexcept;
[[nodiscard]] std::string_view description(ModeChangeCause cause) noexcept;

//! Mode changes per cause, counted over a stream of outputs of one controller. noexcept, no allocation.
class ModeChangeCounter {
 public:
  //! Takes the next cycle's output.
  void observe(const Output& out) noexcept;
  //! Adds another counter's counts (e.g. of another trial).
  void merge(const ModeChangeCounter& other) noexcept;

  [[nodiscard]] std::uint64_t count(ModeChangeCause cause) const noexcept {
    return counts_[static_cast<std::size_t>(cause)];
  }
  [[nodiscard]] std::uint64_t total() const noexcept;

 private:
  [[nodiscard]] ModeChangeCause cause_of(const Output& out) const noexcept;

  std::array<std::uint64_t, kModeChangeCauses> counts_{};
  bool started_ = false;
  Mode mode_ = Mode::Idle;
  int selected_ = -1;
  bool depleted_ = false;         //!< the tank's state the previous cycle's decision read
  bool depleted_latest_ = false;  //!< the tank's state after the previous cycle
  Counters counters_{};
};

}  // namespace sharc
