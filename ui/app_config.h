#pragma once
/// What the app remembers apart from any project: the window's size, the recent projects and the
/// autosave interval (`autosave_seconds`),
/// in `$XDG_CONFIG_HOME/plume/app.json` (default `~/.config/plume/app.json`). A missing or
/// unreadable file gives the defaults (with a warning for an unreadable one); it is written
/// atomically, so a crash never leaves half a file.
#include <filesystem>
#include <string>
#include <vector>

namespace plume::ui {

struct AppConfig {
  int windowWidth = 1600;   ///< screen coordinates, ≥ 640
  int windowHeight = 960;   ///< ≥ 400
  std::vector<std::string> recent;  ///< recent projects and scenes, newest first, at most 10
  std::vector<std::string> recentPlaces;  ///< folders things were chosen in, newest first, at most 10
  double autosaveSeconds = 30.0;    ///< unsaved changes are copied for recovery after this long, in [1, 3600]
};

/// The config file's path (empty when neither XDG_CONFIG_HOME nor HOME is set).
std::filesystem::path configPath();
AppConfig loadConfig(const std::filesystem::path& file);
/// Writes the config; logs (never throws) when it cannot.
void saveConfig(const std::filesystem::path& file, const AppConfig& config);
/// Moves the folder holding `chosen` (a file, or a project folder) to the front of the recent
/// places (builtin scenes are not places).
void addRecentPlace(AppConfig& config, const std::filesystem::path& chosen);
/// Moves `path` to the front of the recent list.
void addRecent(AppConfig& config, const std::string& path);

}  // namespace plume::ui
