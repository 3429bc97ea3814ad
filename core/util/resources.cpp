#include "util/resources.h"

#include <cstdlib>
#include <string>
#include <system_error>

namespace plume {
namespace {

bool isResourceDir(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_directory(p / "examples", ec);
}

std::filesystem::path executableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

std::optional<std::filesystem::path> resourceDir() {
  if (const char* env = std::getenv("PLUME_RESOURCES"); env && *env && isResourceDir(env))
    return std::filesystem::path(env);
  if (const std::filesystem::path exe = executableDir(); !exe.empty()) {
    const std::filesystem::path installed = exe / ".." / "share" / "plume" / "resources";
    if (isResourceDir(installed)) return installed.lexically_normal();
  }
#ifdef PLUME_RESOURCE_DIR
  if (isResourceDir(PLUME_RESOURCE_DIR)) return std::filesystem::path(PLUME_RESOURCE_DIR);
#endif
  return std::nullopt;
}

std::optional<std::filesystem::path> bundledExample(const std::string& builtinName) {
  const std::optional<std::filesystem::path> dir = resourceDir();
  if (!dir) return std::nullopt;
  const std::filesystem::path example = *dir / "examples" / builtinName;
  std::error_code ec;
  if (!std::filesystem::exists(example / "project.json", ec)) return std::nullopt;
  return example;
}

}  // namespace plume
