#include "ui/layer_watch.h"

#include <algorithm>
#include <system_error>

namespace plume::ui {

std::optional<LayerWatcher::Stamp> LayerWatcher::stampOf(const std::filesystem::path& file) {
  std::error_code ec;
  const auto mtime = std::filesystem::last_write_time(file, ec);
  if (ec) return std::nullopt;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) return std::nullopt;
  return Stamp{mtime, size};
}

void LayerWatcher::link(int frame, LayerKind kind, const std::filesystem::path& file) {
  std::erase_if(entries_, [&](const Entry& e) { return e.link.frame == frame && e.link.kind == kind; });
  entries_.push_back({.link = {frame, kind, file}, .known = stampOf(file)});
}

void LayerWatcher::unlink(int frame) {
  std::erase_if(entries_, [&](const Entry& e) { return e.link.frame == frame; });
}

std::vector<LayerLink> LayerWatcher::poll(Clock::time_point now, std::chrono::duration<double> settle) {
  std::vector<LayerLink> out;
  for (Entry& e : entries_) {
    const std::optional<Stamp> s = stampOf(e.link.file);
    if (!s) continue;  // missing now: wait for it to come back
    if (s == e.known) {
      e.changed.reset();
      continue;
    }
    if (s != e.changed) {  // a new change: wait until it settles
      e.changed = s;
      e.since = now;
      continue;
    }
    if (now - e.since < settle) continue;
    e.known = s;
    e.changed.reset();
    out.push_back(e.link);
  }
  return out;
}

std::vector<LayerLink> LayerWatcher::links() const {
  std::vector<LayerLink> out;
  for (const Entry& e : entries_) out.push_back(e.link);
  return out;
}

}  // namespace plume::ui
