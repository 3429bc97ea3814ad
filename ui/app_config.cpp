#include "ui/app_config.h"

#include <algorithm>
#include <cstdlib>

#include "util/fs.h"
#include "util/json_reader.h"
#include "util/log.h"

namespace plume::ui {

std::filesystem::path configPath() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "plume/app.json";
  if (const char* home = std::getenv("HOME"); home && *home) return std::filesystem::path(home) / ".config/plume/app.json";
  return {};
}

AppConfig loadConfig(const std::filesystem::path& file) {
  AppConfig c;
  std::error_code ec;
  if (file.empty() || !std::filesystem::exists(file, ec)) return c;
  try {
    const json::Json j = json::parseFile(file, json::kSettingsFile);
    c.windowWidth = std::max(640, j.value("window_width", c.windowWidth));
    c.windowHeight = std::max(400, j.value("window_height", c.windowHeight));
    c.autosaveSeconds = std::clamp(j.value("autosave_seconds", c.autosaveSeconds), 1.0, 3600.0);
    for (const auto& r : j.value("recent", json::Json::array()))
      if (r.is_string() && c.recent.size() < 10) c.recent.push_back(r.get<std::string>());
    for (const auto& r : j.value("recent_places", json::Json::array()))
      if (r.is_string() && c.recentPlaces.size() < 10) c.recentPlaces.push_back(r.get<std::string>());
  } catch (const std::exception& e) {
    log::warn("ignoring the app settings {}: {}", file.string(), e.what());
    return AppConfig{};
  }
  return c;
}

void saveConfig(const std::filesystem::path& file, const AppConfig& c) {
  if (file.empty()) return;
  try {
    std::filesystem::create_directories(file.parent_path());
    const json::Json j = {{"window_width", c.windowWidth},
                          {"window_height", c.windowHeight},
                          {"autosave_seconds", c.autosaveSeconds},
                          {"recent", c.recent},
                          {"recent_places", c.recentPlaces}};
    fs::writeTextAtomically(file, j.dump(1));
  } catch (const std::exception& e) {
    log::warn("could not save the app settings {}: {}", file.string(), e.what());
  }
}

void addRecent(AppConfig& c, const std::string& path) {
  std::erase(c.recent, path);
  c.recent.insert(c.recent.begin(), path);
  if (c.recent.size() > 10) c.recent.resize(10);
}

void addRecentPlace(AppConfig& c, const std::filesystem::path& chosen) {
  if (chosen.empty() || chosen.string().rfind("builtin:", 0) == 0) return;
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(chosen, ec);
  const std::string folder = (std::filesystem::is_directory(abs, ec) ? abs.parent_path() : abs.parent_path()).string();
  if (folder.empty()) return;
  std::erase(c.recentPlaces, folder);
  c.recentPlaces.insert(c.recentPlaces.begin(), folder);
  if (c.recentPlaces.size() > 10) c.recentPlaces.resize(10);
}

}  // namespace plume::ui
