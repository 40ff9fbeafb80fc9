#include "sharc/live.hpp"

#include "sharc/config_error.hpp"
#include "sharc/controller.hpp"

#include <type_traits>

namespace sharc {

// The table's types are the configuration's own.
#define SHARC_LIVE_TYPE_CHECK(member, type, section, field)                                        \
  static_assert(std::is_same_v<type, std::remove_cvref_t<decltype(std::declval<ControllerConfig&>() \
                                                                       .section.field)>>,        \
                "live parameter " #section "." #field ": type differs from the configuration's");
SHARC_LIVE_PARAMETERS(SHARC_LIVE_TYPE_CHECK)
#undef SHARC_LIVE_TYPE_CHECK

LiveParameters LiveParameters::of(const ControllerConfig& config) {
  LiveParameters live;
#define SHARC_LIVE_READ(member, type, section, field) live.member = config.section.field;
  SHARC_LIVE_PARAMETERS(SHARC_LIVE_READ)
#undef SHARC_LIVE_READ
  return live;
}

void LiveParameters::apply_to(ControllerConfig& config) const {
#define SHARC_LIVE_WRITE(member, type, section, field) config.section.field = member;
  SHARC_LIVE_PARAMETERS(SHARC_LIVE_WRITE)
#undef SHARC_LIVE_WRITE
}

std::string check_live(const ControllerConfig& base, const LiveParameters& next) {
  ControllerConfig copy = base;
  next.apply_to(copy);
  try {
    copy.validate();
  } catch (const ConfigError& e) {
    return e.what();
  }
  // The limits the controller was started with bound the live ones (the start-up YAML is the site's
  // risk assessment; a knob turned while the robot moves must not widen it).
  const auto bound = [](std::string_view name, double value, double limit, std::string_view unit) {
    if (value <= limit) return std::string();
    return std::string(name) + ": must be <= " + std::to_string(limit) + " [" + std::string(unit) +
           "], the limit the controller was started with";
  };
  std::string error = bound("safety.max_velocity", next.max_velocity, base.safety.max_velocity, "m/s");
  if (error.empty()) error = bound("safety.max_acceleration", next.max_acceleration, base.safety.max_acceleration, "m/s^2");
  return error;
}

namespace {

struct NameMatch {
  std::string_view key;  //!< "admittance.damping"
  int axis = -1;         //!< [i], -1: the whole vector
};

NameMatch parse_name(std::string_view name) {
  NameMatch m{name, -1};
  const auto open = name.find('[');
  if (open != std::string_view::npos && name.size() == open + 3 && name.back() == ']' && name[open + 1] >= '0' &&
      name[open + 1] <= '2') {
    m.key = name.substr(0, open);
    m.axis = name[open + 1] - '0';
  }
  return m;
}

template <class Value>
std::string set_value(LiveParameters& live, std::string_view name, const Value& value) {
  const NameMatch want = parse_name(name);
  std::string error = std::string(name) + ": not a live parameter";
  LiveParameters::visit(live, [&](std::string_view key, auto& field) {
    using Field = std::remove_cvref_t<decltype(field)>;
    if (key != want.key) return;
    if constexpr (std::is_same_v<Field, Vec3>) {
      if constexpr (std::is_same_v<Value, Vec3>) {
        if (want.axis < 0) {
          field = value;
          error.clear();
          return;
        }
      } else if constexpr (std::is_same_v<Value, double>) {
        if (want.axis >= 0) {
          field[want.axis] = value;
        } else {
          field = Vec3::Constant(value);  // one value for every axis
        }
        error.clear();
        return;
      }
      error = std::string(name) + ": expects a number or three numbers";
    } else if constexpr (std::is_same_v<Field, bool>) {
      if constexpr (std::is_same_v<Value, bool>) {
        if (want.axis < 0) {
          field = value;
          error.clear();
          return;
        }
      }
      error = std::string(name) + ": expects true or false";
    } else {
      if constexpr (std::is_same_v<Value, double>) {
        if (want.axis < 0) {
          field = value;
          error.clear();
          return;
        }
      }
      error = std::string(name) + ": expects a number";
    }
  });
  return error;
}

}  // namespace

std::string set_live_value(LiveParameters& live, std::string_view name, double value) {
  return set_value(live, name, value);
}
std::string set_live_value(LiveParameters& live, std::string_view name, const Vec3& value) {
  return set_value(live, name, value);
}
std::string set_live_value(LiveParameters& live, std::string_view name, bool value) {
  return set_value(live, name, value);
}

void LiveMailbox::post(const LiveParameters& next) noexcept {
  // The control thread holds the slot only for the copy in take(): wait that out, then overwrite
  // whatever it has not taken yet (the newest change wins).
  for (;;) {
    int s = state_.load(std::memory_order_relaxed);
    if (s != kReading && state_.compare_exchange_weak(s, kWriting, std::memory_order_acquire)) break;
  }
  slot_ = next;
  state_.store(kFull, std::memory_order_release);
}

}  // namespace sharc
