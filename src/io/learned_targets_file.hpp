#pragma once
//! The learned places as a file: the `targets:` block of the one configuration format, so that
//! `--config` (the CLI, the simulator, the ROS node) starts from them.

#include "sharc/learned_targets.hpp"

#include <filesystem>
#include <span>
#include <string>

namespace sharc::io {

//! The `targets:` block with `source` and `learned` (every place, its visits and idle time); `comment`
//! lines (without '#') head the document.
[[nodiscard]] std::string learned_targets_yaml(std::span<const LearnedPlace> places, TargetSource source,
                                               const std::string& comment = {});
//! The store's places.
[[nodiscard]] LearnedPlaces learned_places(const LearnedTargetStore& store);
//! Writes learned_targets_yaml() to `path` completely or not at all (InputError on failure).
void save_learned_targets(const std::filesystem::path& path, const LearnedTargetStore& store,
                          TargetSource source = TargetSource::Learned, const std::string& comment = {});
//! targets.learned of the configuration document at `path` (validated like any --config: InputError
//! at the offending key).
[[nodiscard]] LearnedPlaces load_learned_targets(const std::filesystem::path& path);

}  // namespace sharc::io
