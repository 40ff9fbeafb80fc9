// libFuzzer target: the YAML configuration (io::parse_yaml + io::controller_config).
// Contract: any input either gives a validated ControllerConfig or throws io::InputError (the
// core's ConfigError must have been turned into a located InputError); anything else is a bug.
#include "io/config_yaml.hpp"
#include "io/error.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sharc::io::ConfigDocument doc = sharc::io::parse_yaml(text, "fuzz.yaml");
    const sharc::ControllerConfig config = sharc::io::controller_config(doc);
    // What was accepted must be what the core accepts.
    config.validate();
  } catch (const sharc::io::InputError&) {
  }
  return 0;
}
