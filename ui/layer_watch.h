#pragma once
/// Layers linked to picture files outside the project (a layer exported to paint on in Krita or
/// Photoshop, or one imported from there): when such a file changes on disk, the app reloads it
/// into its layer as one undoable step. The watcher only notices changes — by modification time
/// and size, reported once the file has stayed the same for a moment, so a picture still being
/// written is not read half-way; the editor does the import. UI-free, polled from the UI thread.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "ui/commands.h"

namespace plume::ui {

struct LayerLink {
  int frame = 0;
  LayerKind kind = LayerKind::Color;
  std::filesystem::path file;
};

class LayerWatcher {
 public:
  using Clock = std::chrono::steady_clock;

  /// Links the layer to `file` as it is now (a later change is reported). Replaces an earlier
  /// link of the same layer.
  void link(int frame, LayerKind kind, const std::filesystem::path& file);
  /// Forgets the links of `frame` (the exemplar was removed), or all of them.
  void unlink(int frame);
  void clear() { entries_.clear(); }

  /// The links whose file changed since it was linked or last reported and has not changed
  /// for `settle` since. A file that disappears is not reported (nothing to read); when it
  /// comes back it is.
  std::vector<LayerLink> poll(Clock::time_point now,
                              std::chrono::duration<double> settle = std::chrono::milliseconds(500));

  std::vector<LayerLink> links() const;

 private:
  struct Stamp {
    std::filesystem::file_time_type mtime{};
    std::uintmax_t size = 0;
    bool operator==(const Stamp&) const = default;
  };
  static std::optional<Stamp> stampOf(const std::filesystem::path& file);
  struct Entry {
    LayerLink link;
    std::optional<Stamp> known;    ///< the file as last linked or reported (none: it was missing)
    std::optional<Stamp> changed;  ///< a different stamp, seen since `since`
    Clock::time_point since;
  };
  std::vector<Entry> entries_;
};

}  // namespace plume::ui
