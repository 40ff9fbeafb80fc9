#pragma once
//! The one configuration format: a YAML document with a section per pipeline stage (see
//! config/default.yaml). The core's sections become a ControllerConfig; other layers (sim, ros, ...)
//! read their own sections from the same document.

#include "sharc/controller.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

namespace sharc::io {

//! A parsed YAML document with the file name it came from, for error messages.
struct ConfigDocument {
  std::string file;
  YAML::Node root;
};

//! Parses `path`; syntax errors become InputError with line and column.
[[nodiscard]] ConfigDocument load_yaml(const std::filesystem::path& path);
[[nodiscard]] ConfigDocument parse_yaml(const std::string& text, const std::string& name);

//! Reads the core's sections (period, wrench, admittance, motion, intention, targets, shared, safety)
//! into a validated ControllerConfig. Unknown keys, wrong types and invalid values are InputError at
//! the offending key's line and column. Sections of other layers are listed in `other_sections`.
[[nodiscard]] ControllerConfig controller_config(const ConfigDocument& doc);

//! Top-level sections that belong to layers above the core and are ignored by controller_config().
inline constexpr const char* kOtherSections[] = {"sim", "operator", "case_study", "ros", "learn"};

//! Helpers for other layers reading their own sections with the same error reporting.
[[nodiscard]] double get_double(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] int get_int(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] bool get_bool(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] std::string get_string(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] Vec3 get_vec3(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
//! Throws InputError at `node` for any key of the map not in `allowed`.
void check_keys(const ConfigDocument& doc, const YAML::Node& map, const std::string& path,
                std::initializer_list<const char*> allowed);
//! InputError located at `node`.
[[noreturn]] void fail_at(const ConfigDocument& doc, const YAML::Node& node, const std::string& message);

}  // namespace sharc::io
