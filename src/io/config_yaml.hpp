#pragma once
//! The one configuration format: a YAML document with a section per pipeline stage (config/default.yaml).
//! Every section is read, dumped and documented from its parameter table (sharc/parameters.hpp): the
//! core's sections become a ControllerConfig; other layers (sim, ros, ...) read theirs from the same
//! document with the same functions.

#include "sharc/controller.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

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
//! into a validated ControllerConfig: an omitted key keeps its default (the table's). Unknown keys and
//! sections, wrong types and invalid values are InputError at the offending key's line and column.
[[nodiscard]] ControllerConfig controller_config(const ConfigDocument& doc);

//! Top-level sections that belong to layers above the core and are ignored by controller_config().
inline constexpr std::string_view kOtherSections[] = {"operator", "case_study", "interface", "ros"};

//! Helpers for reading values with the same error reporting.
[[nodiscard]] double get_double(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] int get_int(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] bool get_bool(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] std::string get_string(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
[[nodiscard]] Vec3 get_vec3(const ConfigDocument& doc, const YAML::Node& node, const std::string& path);
//! Throws InputError at the first key of the map not in `allowed`, listing the allowed ones; also
//! refuses duplicate keys.
void check_keys(const ConfigDocument& doc, const YAML::Node& map, const std::string& path,
                const std::vector<std::string>& allowed);
void check_keys(const ConfigDocument& doc, const YAML::Node& map, const std::string& path,
                std::initializer_list<const char*> allowed);
//! InputError located at `node`.
[[noreturn]] void fail_at(const ConfigDocument& doc, const YAML::Node& node, const std::string& message);
//! InputError located at `node` about the value of `field` ("safety.force_limit"): the message is
//! "field: what", and InputError::field() names it (for adapters that point at the key, e.g. Python's
//! ConfigError).
[[noreturn]] void fail_field(const ConfigDocument& doc, const YAML::Node& node, const std::string& field,
                             const std::string& what);
//! The node a validation error's field ("admittance.mass[1]") names, or the nearest existing parent.
[[nodiscard]] YAML::Node locate(const YAML::Node& root, const std::string& field);

//! One value of each parameter type, read from YAML (InputError at the node when it does not parse).
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, double& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, int& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, unsigned& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, std::size_t& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, bool& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, std::string& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, Vec3& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, Quat& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, AxisFlags& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, Points& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, BehaviourMap& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, PredictionRule& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, TargetSource& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, LearnedPlaces& v);
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, AdmittanceLaw& v);

//! One value of each parameter type as YAML text ("0.001", "[0.2, -0.6, 0.15]"); lists and maps as
//! indented block lines (`block` gets them, `inline_text` is then empty).
struct ValueText {
  std::string inline_text;
  std::vector<std::string> block;
};
[[nodiscard]] ValueText value_text(double v);
[[nodiscard]] ValueText value_text(int v);
[[nodiscard]] ValueText value_text(unsigned v);
[[nodiscard]] ValueText value_text(std::size_t v);
[[nodiscard]] ValueText value_text(bool v);
[[nodiscard]] ValueText value_text(const std::string& v);
[[nodiscard]] ValueText value_text(const Vec3& v);
[[nodiscard]] ValueText value_text(const Quat& v);
[[nodiscard]] ValueText value_text(const AxisFlags& v);
[[nodiscard]] ValueText value_text(const Points& v);
[[nodiscard]] ValueText value_text(const BehaviourMap& v);
[[nodiscard]] ValueText value_text(PredictionRule v);
[[nodiscard]] ValueText value_text(TargetSource v);
[[nodiscard]] ValueText value_text(const LearnedPlaces& v);
[[nodiscard]] ValueText value_text(AdmittanceLaw v);
//! The type as docs/PARAMETERS.md names it.
[[nodiscard]] std::string_view type_name(double);
[[nodiscard]] std::string_view type_name(int);
[[nodiscard]] std::string_view type_name(unsigned);
[[nodiscard]] std::string_view type_name(std::size_t);
[[nodiscard]] std::string_view type_name(bool);
[[nodiscard]] std::string_view type_name(const std::string&);
[[nodiscard]] std::string_view type_name(const Vec3&);
[[nodiscard]] std::string_view type_name(const Quat&);
[[nodiscard]] std::string_view type_name(const AxisFlags&);
[[nodiscard]] std::string_view type_name(const Points&);
[[nodiscard]] std::string_view type_name(const BehaviourMap&);
[[nodiscard]] std::string_view type_name(PredictionRule);
[[nodiscard]] std::string_view type_name(TargetSource);
[[nodiscard]] std::string_view type_name(const LearnedPlaces&);
[[nodiscard]] std::string_view type_name(AdmittanceLaw);

namespace detail {

// The names a struct's table declares (parameters, then sections), for unknown-key messages.
struct NameCollector {
  std::vector<std::string>& names;
  template <class T>
  void operator()(const ParameterInfo& p, const T&) const { names.emplace_back(p.name); }
  template <class Sub>
  void section(const SectionInfo& s, const Sub&) const { names.emplace_back(s.name); }
};

template <class Config>
std::vector<std::string> names_of(const Config& c) {
  std::vector<std::string> names;
  NameCollector collect{names};
  Config::visit_parameters(c, collect);
  if constexpr (HasSections<Config>) Config::visit_sections(c, collect);
  return names;
}

template <class Config>
void read_into(const ConfigDocument& doc, const YAML::Node& node, const std::string& path, Config& config,
               const std::vector<std::string>& also_allowed = {});

struct SectionReader {
  const ConfigDocument& doc;
  const YAML::Node node;
  std::string prefix;  //!< "safety." ("" at the top level)

  template <class T>
  void operator()(const ParameterInfo& p, T& value) const {
    const std::string key(p.name);
    if (node[key]) read_value(doc, node[key], prefix + key, value);
  }
  template <class Sub>
  void section(const SectionInfo& s, Sub& sub) const {
    const std::string key(s.name);
    if (node[key]) read_into(doc, node[key], prefix + key, sub);
  }
};

template <class Config>
void read_into(const ConfigDocument& doc, const YAML::Node& node, const std::string& path, Config& config,
               const std::vector<std::string>& also_allowed) {
  std::vector<std::string> allowed = names_of(config);
  allowed.insert(allowed.end(), also_allowed.begin(), also_allowed.end());
  check_keys(doc, node, path, allowed);
  const SectionReader reader{doc, node, path.empty() ? std::string() : path + "."};
  Config::visit_parameters(config, reader);
  if constexpr (HasSections<Config>) Config::visit_sections(config, reader);
}

// Lines of a YAML dump: the keys of one mapping with their values and comments, aligned.
struct DumpWriter {
  std::ostringstream& out;
  std::string indent;
  bool comments;

  struct Row {
    std::string key_value;
    std::string comment;
    std::vector<std::string> block;
  };
  std::vector<Row> rows;

  static std::string comment_of(const ParameterInfo& p) {
    std::string c(p.description);
    if (!p.unit.empty()) c += " [" + std::string(p.unit) + "]";
    return c;
  }
  template <class T>
  void operator()(const ParameterInfo& p, const T& value) {
    ValueText t = value_text(value);
    rows.push_back(Row{indent + std::string(p.name) + ":" + (t.inline_text.empty() ? "" : " " + t.inline_text),
                       comment_of(p), std::move(t.block)});
  }
  void flush() {
    std::size_t width = 0;
    for (const Row& r : rows) width = std::max(width, r.key_value.size());
    for (const Row& r : rows) {
      out << r.key_value;
      if (comments && !r.comment.empty()) out << std::string(width - r.key_value.size() + 2, ' ') << "# " << r.comment;
      out << '\n';
      for (const std::string& line : r.block) out << indent << "  " << line << '\n';
    }
    rows.clear();
  }
  template <class Sub>
  void section(const SectionInfo& s, const Sub& sub) {
    flush();
    out << '\n' << indent << s.name << ':';
    if (comments) out << "  # " << s.description;
    out << '\n';
    DumpWriter nested{out, indent + "  ", comments, {}};
    Sub::visit_parameters(sub, nested);
    if constexpr (HasSections<Sub>) Sub::visit_sections(sub, nested);
    nested.flush();
  }
};

// Markdown tables of the parameters, one per section.
struct MarkdownWriter {
  std::ostringstream& out;
  std::string prefix;  //!< "safety."
  bool open = false;

  static std::string escape(std::string_view text) {
    std::string s;
    for (char c : text) s += c == '|' ? std::string("\\|") : std::string(1, c);
    return s;
  }
  static std::string cell(const ValueText& t) {
    if (!t.inline_text.empty()) return "`" + t.inline_text + "`";
    std::string s;
    for (const std::string& line : t.block) s += (s.empty() ? "" : "<br>") + ("`" + line + "`");
    return s.empty() ? "(empty)" : s;
  }
  template <class T>
  void operator()(const ParameterInfo& p, const T& value) {
    if (!open) {
      out << "| key | type | default | unit | bounds | description |\n|---|---|---|---|---|---|\n";
      open = true;
    }
    const bool numeric = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;
    const bool vector = std::is_same_v<T, Vec3> || std::is_same_v<T, Points>;
    const std::string bounds = (numeric || vector) ? escape(p.bounds.requirement().substr(8)) : std::string("-");
    out << "| `" << prefix << p.name << "` | " << type_name(value) << " | " << escape(cell(value_text(value)))
        << " | " << (p.unit.empty() ? "-" : escape(p.unit)) << " | " << bounds << " | " << escape(p.description)
        << " |\n";
  }
  template <class Sub>
  void section(const SectionInfo& s, const Sub& sub) {
    out << "\n### `" << prefix << s.name << "`: " << s.description << "\n\n";
    MarkdownWriter nested{out, prefix + std::string(s.name) + ".", false};
    Sub::visit_parameters(sub, nested);
    if constexpr (HasSections<Sub>) Sub::visit_sections(sub, nested);
    out << (nested.open ? "" : "(no parameters of its own)\n");
    open = false;
  }
};

}  // namespace detail

//! Reads the section at `node` (a mapping; absent: nothing changes) into `config`, whose fields keep
//! their values where a key is omitted. Keys not in the table are refused, naming the valid ones.
//! Does not validate: call the config's own validate() and report its ConfigError with locate().
template <class Config>
void read_section(const ConfigDocument& doc, const YAML::Node& node, const std::string& path, Config& config) {
  if (node) detail::read_into(doc, node, path, config);
}

//! `config` as YAML: `key: value` lines in table order, nested sections indented, each with its
//! description and unit as a comment when `comments`.
template <class Config>
void dump_yaml(std::ostringstream& out, const Config& config, bool comments) {
  detail::DumpWriter w{out, "", comments, {}};
  Config::visit_parameters(config, w);
  if constexpr (HasSections<Config>) Config::visit_sections(config, w);
  w.flush();
}

//! `config` as a section of a YAML dump (`name:` and its keys indented below).
template <class Config>
void dump_yaml_section(std::ostringstream& out, const SectionInfo& section, const Config& config, bool comments) {
  detail::DumpWriter w{out, "", comments, {}};
  w.section(section, config);
}

//! Markdown tables (key, type, default, unit, bounds, description) of `config`'s parameters, with the
//! values of `config` as the defaults column.
template <class Config>
void parameters_markdown(std::ostringstream& out, const SectionInfo& section, const Config& config) {
  detail::MarkdownWriter w{out, "", false};
  w.section(section, config);
}
//! The same for a top-level document: its own keys in one table, then its sections.
template <class Config>
void parameters_markdown(std::ostringstream& out, const Config& config) {
  detail::MarkdownWriter w{out, "", false};
  Config::visit_parameters(config, w);
  if constexpr (HasSections<Config>) Config::visit_sections(config, w);
}

}  // namespace sharc::io
