#include "sharc/mode_changes.hpp"

namespace sharc {

std::string_view to_string(ModeChangeCause cause) noexcept {
  switch (cause) {
#define SHARC_MODE_CHANGE_NAME(name, doc) \
  case ModeChangeCause::name: return #name;
    SHARC_MODE_CHANGE_CAUSES(SHARC_MODE_CHANGE_NAME)
#undef SHARC_MODE_CHANGE_NAME
  }
  return "unknown";
}

std::string_view description(ModeChangeCause cause) noexcept {
  switch (cause) {
#define SHARC_MODE_CHANGE_DOC(name, doc) \
  case ModeChangeCause::name: return doc;
    SHARC_MODE_CHANGE_CAUSES(SHARC_MODE_CHANGE_DOC)
#undef SHARC_MODE_CHANGE_DOC
  }
  return "";
}

ModeChangeCause ModeChangeCounter::cause_of(const Output& out) const noexcept {
  const Counters& c = out.counters;
  if (mode_ == Mode::Hold || out.mode == Mode::Hold) return ModeChangeCause::hold;
  // The decision of this cycle read the tank as the previous cycle left it.
  if (depleted_latest_ != depleted_) return ModeChangeCause::tank;
  if (c.targets_selected != counters_.targets_selected || c.target_switches != counters_.target_switches)
    return ModeChangeCause::selection;
  if (c.targets_reached != counters_.targets_reached) return ModeChangeCause::reach;
  if (c.decision_restarts != counters_.decision_restarts) return ModeChangeCause::restart;
  if (c.overrides != counters_.overrides) return ModeChangeCause::override;
  if (c.targets_released != counters_.targets_released) return ModeChangeCause::release;
  if (selected_ >= 0 && out.selected_target == selected_) return ModeChangeCause::behaviour;
  return ModeChangeCause::other;
}

void ModeChangeCounter::observe(const Output& out) noexcept {
  if (started_ && out.mode != mode_) ++counts_[static_cast<std::size_t>(cause_of(out))];
  started_ = true;
  mode_ = out.mode;
  selected_ = out.selected_target;
  depleted_ = depleted_latest_;
  depleted_latest_ = out.tank_depleted;
  counters_ = out.counters;
}

void ModeChangeCounter::merge(const ModeChangeCounter& other) noexcept {
  for (std::size_t i = 0; i < kModeChangeCauses; ++i) counts_[i] += other.counts_[i];
}

std::uint64_t ModeChangeCounter::total() const noexcept {
  std::uint64_t sum = 0;
  for (const std::uint64_t n : counts_) sum += n;
  return sum;
}

}  // namespace sharc
