#pragma once
/// OpenVDB sequences as a VolumeSource, and VDB export.
///
/// Reads float and vec3 grids (half or full precision, BLOSC/ZIP/none, any linear transform),
/// converts staggered (MAC) velocity to cell centres, maps grid names to canonical channels
/// through aliases (Blender/Mantaflow, Houdini, EmberGen) unless an explicit mapping is given,
/// and densifies each grid over its active bounding box (DenseGrid).
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "scene/volume.h"

namespace plume::scene {

struct VdbSequenceOptions {
  /// File pattern: `smoke_####.vdb` (# run = zero-padded frame), `smoke_%04d.vdb`, or a single
  /// file without a frame field (then every frame reads that file).
  std::string pattern;
  int fileFrameOffset = 0;  ///< file number = scene frame + offset
  /// Explicit mapping canonical channel → grid name in the file; overrides the aliases.
  /// For colour, "color" may map to a vec3 grid; color_r/g/b to float grids.
  std::map<std::string, std::string> gridMapping;
  VolumeUnits units;
  NonFinitePolicy nonFinite = NonFinitePolicy::Error;
  OutlierOptions outliers;
  /// Extra transform applied after the file's own (e.g. Blender's missing domain translation).
  glm::dmat4 worldFromFile{1.0};
  /// Velocity staggering: "auto" (from the grid class metadata), "staggered" or "centred".
  std::string velocityLayout = "auto";
  /// Channels to load; empty = every channel found.
  std::vector<std::string> channels;
};

/// Expands a pattern for a file frame number (`####` → 0042, `%04d` → 0042).
std::filesystem::path expandFramePattern(const std::string& pattern, int fileFrame);

/// The canonical channel a grid name maps to by alias ("" when none), case-insensitively.
/// A vec3 colour grid (color, Cd) maps to "color", which loads as color_r/g/b; split colour
/// grids (color_r, Cd.x, color.g, ...) map to color_r/g/b. Exposed for tests/info.
std::string canonicalChannelForGridName(const std::string& gridName);

std::shared_ptr<const VolumeSource> makeVdbSequence(VdbSequenceOptions options);

/// Writes one frame as a VDB file (float grids by canonical name, "velocity" as a cell-centred
/// vec3 grid; half precision when `half`; BLOSC compression), atomically.
void writeVdbFrame(const std::filesystem::path& path, const VolumeFrame& frame, bool half = false);

}  // namespace plume::scene
