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
    const json::Json j = json::Json::parse(fs::readText(file));
    c.windowWidth = std::max(640, j.value("window_width", c.windowWidth));
    c.windowHeight = std::max(400, j.value("window_height", c.windowHeight));
    c.autosaveSeconds = std::clamp(j.value("autosave_seconds", c.autosaveSeconds), 1.0, 3600.0);
    for (const auto& r : j.value("recent", json::Json::array()))
      if (r.is_string() && c.recent.size() < 10) c.recent.push_back(r.get<std::string>());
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
                          {"recent", c.recent}};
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

}  // namespace plume::ui
