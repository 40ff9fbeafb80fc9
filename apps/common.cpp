#include "common.hpp"

#include <cstdlib>

namespace sharc::cli {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("SHARC_DATA_DIR")) return env;
  return SHARC_SOURCE_DIR;
}

std::filesystem::path or_default(const std::string& path, const char* bundled) {
  return path.empty() ? data_dir() / bundled : std::filesystem::path(path);
}

}  // namespace sharc::cli
