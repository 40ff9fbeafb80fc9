#include "sim/interface_config.hpp"

#include "io/error.hpp"

#include <stdexcept>
#include <utility>
#include <vector>

namespace sharc::sim {

namespace {
// Every parameter as (key, YAML text), in table order: two configurations compare key by key.
std::vector<std::pair<std::string, std::string>> texts(const InterfaceConfig& c) {
  std::vector<std::pair<std::string, std::string>> rows;
  InterfaceConfig::visit_parameters(c, [&](const ParameterInfo& p, const auto& v) {
    rows.emplace_back(std::string(p.name), io::value_text(v).inline_text);
  });
  return rows;
}
}  // namespace

InterfaceConfig interface_config(const io::ConfigDocument& doc) {
  const std::string section(kInterfaceSection.name);
  const YAML::Node n = doc.root[section];
  InterfaceConfig c;
  if (n && n.IsMap() && n["profile"]) {
    io::read_value(doc, n["profile"], section + ".profile", c.profile);
    if (c.profile != "custom") {
      try {
        c = interface_profile(c.profile);
      } catch (const std::invalid_argument&) {
        io::fail_field(doc, n["profile"], section + ".profile",
                       "'" + c.profile + "' is not one of none, iiwa_stack, custom");
      }
    }
  }
  const InterfaceConfig profile = c;
  io::read_section(doc, n, section, c);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    io::fail_field(doc, io::locate(doc.root, e.field()), e.field(), e.message());
  }
  if (c.profile == "custom") return c;
  const auto given = texts(c), fixed = texts(profile);
  for (std::size_t i = 0; i < given.size(); ++i)
    if (given[i].second != fixed[i].second)
      io::fail_field(doc, n[given[i].first], section + "." + given[i].first,
                     "profile " + c.profile + " sets " + fixed[i].second + " (profile: custom to choose it)");
  return c;
}

}  // namespace sharc::sim
