#include "data_path.h"

#include <cstdlib>
#include <filesystem>

namespace mocap {

std::string dataDirectory() {
  if (const char* env = std::getenv("MOCAP_DATA_DIR"); env && *env) return env;
  std::error_code ec;
  if (std::filesystem::is_directory(MOCAP_SOURCE_DATA_DIR, ec)) return MOCAP_SOURCE_DATA_DIR;
  return MOCAP_INSTALLED_DATA_DIR;
}

std::string dataPath(const std::string& relative) {
  return (std::filesystem::path(dataDirectory()) / relative).string();
}

}  // namespace mocap
