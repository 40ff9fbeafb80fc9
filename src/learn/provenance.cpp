#include "learn/provenance.hpp"

#include "io/json_number.hpp"

#include <cstdlib>
#include <ctime>

namespace sharc::learn {

std::string utc_date() {
  std::time_t now = std::time(nullptr);
  if (const char* e = std::getenv("SOURCE_DATE_EPOCH")) now = static_cast<std::time_t>(std::strtoll(e, nullptr, 10));
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::json training_provenance(const Dataset& data, const TrainResult& result, std::uint64_t seed,
                                   std::string_view arch, std::string_view command) {
  nlohmann::json prov;
  prov["samples"] = data.size();
  prov["class_counts"] = nlohmann::json::object();
  const auto counts = data.class_counts();
  for (std::size_t k = 0; k < data.class_names.size(); ++k) prov["class_counts"][data.class_names[k]] = counts[k];
  prov["seed"] = seed;
  prov["arch"] = arch;
  prov["command"] = command;
  prov["trainer"] = {{"optimiser", "adam"},
                     {"loss", "softmax cross-entropy"},
                     {"epochs_run", result.epochs_run},
                     {"best_epoch", result.best_epoch},
                     {"train_rows", result.train_rows},
                     {"validation_rows", result.validation_rows},
                     {"train_accuracy", result.train_accuracy},
                     {"validation_accuracy", io::json_number(result.validation_accuracy)}};
  prov["date"] = utc_date();
  prov["sharc_version"] = SHARC_VERSION;
  return prov;
}

}  // namespace sharc::learn
