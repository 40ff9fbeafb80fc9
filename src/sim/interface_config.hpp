#pragma once
//! The `interface` section of the configuration document (sim/interface.hpp).

#include "io/config_yaml.hpp"
#include "sim/interface.hpp"

namespace sharc::sim {

//! Reads the `interface` section (all keys optional). A named profile (`none`, `iiwa_stack`) gives
//! every value; a key that contradicts it is an error (`profile: custom` takes the keys, with `none`'s
//! values for the omitted ones). Throws io::InputError at the offending key.
[[nodiscard]] InterfaceConfig interface_config(const io::ConfigDocument& doc);

}  // namespace sharc::sim
