#pragma once
/// A Plume project: a folder with a manifest `project.json` (versioned schema: the scene, the
/// feature settings, the exemplar frames with their annotations, the selection report and the
/// style parameters) plus the annotation and image files it names (docs/formats.md).
///
/// Crash safety: every data file is named by a hash of its content
/// (`exemplars/color_0114_3f9a….png`), so saving never overwrites a file the current manifest
/// names. A save writes the new data files first, then atomically replaces the manifest (temp
/// file, fsync, rename), and only then deletes the data files no manifest names any more. A
/// crash at any point leaves the old or the new project complete, never a mix.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "learn/annotation.h"
#include "util/json_reader.h"
#include "util/run_context.h"

namespace plume::project {

/// The manifest's schema version. 2: the style may hold the `relocation` and `smoothing` groups
/// (controlled fluctuations, orientation smoothing). 3: the optional `labels` (named region
/// labels) and `swatches` (the artist's palette). Versions 1 and 2 are read (the same schema
/// without those parts); saving writes the current version.
inline constexpr int kProjectVersion = 3;

/// A named region label (paper §7.1's optional region layer): the colour its pixels carry in
/// every exemplar's region layer. Pixels of the layer that are transparent are unlabelled.
struct RegionLabel {
  std::string name;
  glm::vec3 color{1.0f};  ///< sRGB-encoded [0, 1], as painted
  bool operator==(const RegionLabel&) const = default;
};

/// A region layer colour quantised to 8 bits per channel (what a PNG stores).
using LabelColor = std::array<std::uint8_t, 3>;
LabelColor labelColor(glm::vec3 rgb);

struct Project {
  /// The scene as given to `new`: `builtin:NAME?…`, or a path (stored relative to the project
  /// folder when it is inside or beside it, so a project folder can be moved with its shot).
  std::string scene;
  std::string featureQuality = "standard";             ///< feature preset
  std::map<std::string, std::string> featureSettings;  ///< `--set` overrides, key → text
  std::vector<learn::ExemplarAnnotation> exemplars;    ///< by frame, ascending
  std::optional<int> validationFrame;                  ///< from exemplar selection
  json::Json selection;                                ///< last exemplar-selection report (null when none)
  json::Json style;                                    ///< style parameters (null: defaults)
  std::vector<RegionLabel> labels;                     ///< named region labels, in the artist's order
  std::vector<glm::vec3> swatches;                     ///< the artist's palette, sRGB-encoded [0, 1]

  /// The exemplar of `frame`, or null.
  learn::ExemplarAnnotation* exemplar(int frame);
  const learn::ExemplarAnnotation* exemplar(int frame) const;
};

/// Region label ids the same in every exemplar of `project`: 0 for unlabelled (transparent)
/// pixels, 1 + the index of each named label, then the colours no label names (a layer
/// imported from elsewhere), numbered in colour order.
std::map<LabelColor, int> regionLabelIds(const Project& project);

/// The manifest path of a project folder.
std::filesystem::path manifestPath(const std::filesystem::path& dir);

/// Reads a project folder. Throws InputError naming the manifest and key, or the data file,
/// for an unknown version, a malformed manifest, a missing or unreadable file, or an image
/// whose size differs from its exemplar's.
Project loadProject(const std::filesystem::path& dir);

/// Saves (creating the folder if needed) crash-safely as described above. `faultPoint`, when
/// given, is called with "exemplar-written" (after each exemplar's data files), "data-written"
/// (before the manifest is replaced) and "manifest-written" (before unused files are deleted);
/// tests throw from it to simulate a crash at those points, and cancelBeforeManifest stops there.
void saveProject(const std::filesystem::path& dir, const Project& project,
                 const std::function<void(std::string_view)>& faultPoint = {});

/// A faultPoint for saveProject that throws Cancelled at each point before the manifest is
/// replaced once `cancel` is cancelled: an interrupted save leaves the project as it was (the data
/// files it wrote are unnamed; the next save removes them). After the commit point it finishes.
std::function<void(std::string_view)> cancelBeforeManifest(const CancelToken& cancel);

/// The scene spec of a project resolved for opening: builtin specs unchanged, relative paths
/// taken from the project folder.
std::string resolvedScene(const std::filesystem::path& dir, const Project& project);

/// Reads and writes the Plume strokes file (`{"plume_strokes": 1, "strokes": [{"points":
/// [[x, y], …], "width": w}]}`).
std::vector<learn::StrokeAnnotation> readStrokes(const std::filesystem::path& file);
std::string strokesText(const std::vector<learn::StrokeAnnotation>& strokes);

}  // namespace plume::project
