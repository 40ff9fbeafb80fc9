#include "io/learned_targets_file.hpp"

#include "io/atomic_file.hpp"
#include "io/config_yaml.hpp"

#include <sstream>

namespace sharc::io {

std::string learned_targets_yaml(std::span<const LearnedPlace> places, TargetSource source,
                                 const std::string& comment) {
  std::ostringstream out;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << '\n';
  out << "targets:\n  source: " << to_string(source) << '\n';
  const ValueText text = value_text(LearnedPlaces(places.begin(), places.end()));
  out << "  learned:";
  if (text.block.empty()) {
    out << ' ' << text.inline_text << '\n';
  } else {
    out << '\n';
    for (const std::string& line : text.block) out << "    " << line << '\n';
  }
  return out.str();
}

LearnedPlaces learned_places(const LearnedTargetStore& store) {
  LearnedPlaces places(store.size());
  places.resize(store.save(places));
  return places;
}

void save_learned_targets(const std::filesystem::path& path, const LearnedTargetStore& store, TargetSource source,
                          const std::string& comment) {
  write_file_atomically(path, learned_targets_yaml(learned_places(store), source, comment));
}

LearnedPlaces load_learned_targets(const std::filesystem::path& path) {
  return controller_config(load_yaml(path)).targets.learned;
}

}  // namespace sharc::io
