#pragma once
//! The live parameters (SHARC_LIVE_PARAMETERS, sharc/live.hpp) as dynamic_reconfigure sees them: a
//! number by its member name ("decision_time"), a vector as one number per base axis ("damping_x",
//! "damping_y", "damping_z"), shared/passive as "shared". dynamic_reconfigure has no vectors, and its
//! names may not contain dots. One mapping, used by the .cfg generator (live_cfg_main.cpp) and by the
//! node (live_reconfigure.cpp), so the two cannot differ.

#include "sharc/live.hpp"

#include <string>
#include <string_view>
#include <type_traits>

namespace sharc::ros1 {

namespace detail {
template <class Value, class Visitor>
void visit_reconfigure_one(std::string_view member, std::string_view key, Value& value, Visitor& visitor) {
  if constexpr (std::is_same_v<std::remove_const_t<Value>, Vec3>) {
    static constexpr std::string_view kAxes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i)
      visitor(std::string(member) + "_" + std::string(kAxes[i]),
              std::string(key) + "[" + std::to_string(i) + "]", value[i]);
  } else {
    static_assert(std::is_same_v<std::remove_const_t<Value>, double> || std::is_same_v<std::remove_const_t<Value>, bool>,
                  "a live parameter dynamic_reconfigure cannot carry");
    visitor(std::string(member), std::string(key), value);
  }
}
}  // namespace detail

//! visitor(std::string name, std::string key, double& | bool& value) for every dynamic_reconfigure
//! parameter, in the table's order; `key` is the core's name of it ("admittance.damping[0]",
//! "targets.decision_time", "shared.enabled"). `Live` is LiveParameters, const or not.
template <class Live, class Visitor>
void visit_reconfigure(Live& live, Visitor&& visitor) {
#define SHARC_RECONFIGURE_VISIT(member, type, section, field) \
  detail::visit_reconfigure_one(#member, #section "." #field, live.member, visitor);
  SHARC_LIVE_PARAMETERS(SHARC_RECONFIGURE_VISIT)
#undef SHARC_RECONFIGURE_VISIT
}

}  // namespace sharc::ros1
