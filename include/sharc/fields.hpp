#pragma once
//! One declaration per output field, as parameters.hpp does for the parameters. A struct that the
//! controller reports (Output, Counters, DecisionCounters) lists its fields once, in a table:
//!
//!   #define SHARC_CONTROLLER_COUNTERS(F)
//!     F(cycles, std::uint64_t, 0, "", "control cycles run")  ...
//!
//! (name, type, initial value, unit, one-line description). SHARC_FIELDS(Struct, table) declares the
//! fields and the visits that hand each one with its FieldInfo to a visitor (`visit_fields`: the value,
//! `visit_members`: the member pointer). Every adapter
//! that exports them (the replay table, the Python and web bindings, the ROS status, the case study's
//! sums and summary.json) is such a visitor; one that leaves a field out says so, with the reason, in
//! a list of FieldExclusion that the tests check against the table.

#include <cstddef>
#include <span>
#include <string_view>

namespace sharc {

//! What a table row says of a field besides its type and initial value.
struct FieldInfo {
  std::string_view name;         //!< the C++ member's name
  std::string_view unit;         //!< SI unit, "" when dimensionless or a count
  std::string_view description;  //!< one line
};

//! A field an adapter does not export, and why.
struct FieldExclusion {
  std::string_view name;
  std::string_view reason;
};

//! True if `name` is among `excluded`.
[[nodiscard]] constexpr bool excluded(std::span<const FieldExclusion> excluded, std::string_view name) noexcept {
  for (const FieldExclusion& e : excluded)
    if (e.name == name) return true;
  return false;
}

//! Expands a table row into a member with its initial value.
#define SHARC_FIELD_MEMBER(name, type, init, unit, doc) type name = init;
//! Expands a table row of struct `Self` into a visitor call with the member's pointer.
#define SHARC_FIELD_POINTER(name, type, init, unit, doc) visitor(::sharc::FieldInfo{#name, unit, doc}, &Self::name);
//! Declares the members of `TABLE` in struct `SELF` and two visits over them:
//! `visit_members(visitor)` calls visitor(FieldInfo, &SELF::member) (an adapter that needs the member
//! itself, e.g. to bind it as a property), `visit_fields(object, visitor)` visitor(FieldInfo, object.member)
//! (object: a SELF, const or not).
#define SHARC_FIELDS(SELF, TABLE)                                              \
  TABLE(SHARC_FIELD_MEMBER)                                                    \
  template <class Visitor>                                                     \
  static void visit_members(Visitor&& visitor) {                               \
    using Self = SELF;                                                         \
    TABLE(SHARC_FIELD_POINTER)                                                 \
  }                                                                            \
  SHARC_FIELDS_BY_MEMBERS

//! `visit_fields(object, visitor)` from the struct's `visit_members`.
#define SHARC_FIELDS_BY_MEMBERS                                                \
  template <class Object, class Visitor>                                       \
  static void visit_fields(Object& object, Visitor&& visitor) {                \
    visit_members([&](const ::sharc::FieldInfo& info, auto member) { visitor(info, object.*member); }); \
  }

//! Adds every field of `x` to `sum` (counters summed over runs).
template <class Struct>
void add_fields(Struct& sum, const Struct& x) noexcept {
  Struct::visit_members([&](const FieldInfo&, auto member) { sum.*member += x.*member; });
}

}  // namespace sharc
