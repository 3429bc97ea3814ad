#pragma once
/// Shared test helpers: temporary folders, access to ../shared/data (skipped with a message when
/// absent), running plume-cli.
#include <filesystem>
#include <optional>
#include <string>

namespace plume::test {

/// A fresh empty folder under the system temp dir, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "plume-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// ../shared/data/scenes/<name>, or nullopt (after printing why) when ../shared is absent.
std::optional<std::filesystem::path> sharedScene(const std::string& name);

/// Result of running plume-cli.
struct CliResult {
  int exitCode = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};
/// Runs the built plume-cli with the given argument string (shell-quoted by the caller).
CliResult runCli(const std::string& args);

/// True in the sanitizer build's ctest (PLUME_SANITIZED=1, tests/CMakeLists.txt): processes run
/// 5–10× slower there, so tests that bound a reaction time (an interrupt's) scale the bound by
/// slowdown() and tests that repeat a fault for confidence repeat it less.
bool sanitized();
double slowdown();

/// Writes text to a file (creating folders).
void writeFile(const std::filesystem::path& path, const std::string& text);

}  // namespace plume::test
