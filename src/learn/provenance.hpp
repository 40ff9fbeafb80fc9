#pragma once
//! The provenance a trained model carries in its file (`sharc train` and `sharc.learn.train` write the
//! same block): what it learnt from, with which settings, when, and by which version of sharc.

#include "learn/dataset.hpp"
#include "learn/trainer.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>

namespace sharc::learn {

//! The UTC date and time, ISO 8601; SOURCE_DATE_EPOCH (reproducible builds) overrides the clock.
[[nodiscard]] std::string utc_date();

//! samples, class_counts, seed, arch, command, the trainer's figures (optimiser, loss, epochs, rows,
//! accuracies), date and sharc_version. The caller adds what only it knows (the data files, a note).
[[nodiscard]] nlohmann::json training_provenance(const Dataset& data, const TrainResult& result, std::uint64_t seed,
                                                 std::string_view arch, std::string_view command);

}  // namespace sharc::learn
