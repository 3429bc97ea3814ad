#pragma once
/// Raw VDB file access below the VolumeSource level, without exposing OpenVDB types:
/// writing grids exactly as described (any class, transform, precision, compression; used by
/// writeVdbFrame, tools and tests that build fixture files in code) and reading the per-grid
/// compression flags that io::File does not report.
///
/// Conventions: values are given on an index-space box [origin, origin + dims) of VDB voxel
/// coordinates, x fastest, then y, then z; vector values interleave their three components.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace plume::scene {

/// Compression of a written VDB file (OpenVDB also masks inactive values in every mode).
enum class VdbCompression { None, Zip, Blosc };

/// One grid to write.
struct VdbRawGrid {
  std::string name;
  int components = 1;                    ///< 1 = float grid, 3 = vec3s grid
  std::string gridClass = "fog volume";  ///< "fog volume", "staggered", "level set", "unknown"
  glm::ivec3 origin{0};                  ///< VDB index of the first value
  glm::ivec3 dims{0};                    ///< box size in voxels (0 in any axis = no voxels)
  std::vector<float> values;             ///< dims.x·dims.y·dims.z·components values
  float background = 0.0f;
  /// Voxels equal to the background are still activated (a dense box); when false they stay
  /// inactive, as OpenVDB's copyFromDense does.
  bool activateBackground = true;
  glm::dmat4 indexToWorld{1.0};  ///< linear index → world map of the grid
  /// Writes a non-linear frustum transform instead of indexToWorld (for error paths).
  bool frustum = false;
  bool half = false;  ///< store floats as 16-bit halves
  /// Extra string metadata stored on the grid.
  std::map<std::string, std::string> metadata;
  /// Active tiles added to a float grid after its box: (origin, level, value), OpenVDB's levels —
  /// a level-1 tile covers 8³ voxels, level 2 128³, level 3 4096³.
  struct Tile {
    glm::ivec3 origin{0};
    int level = 2;
    float value = 1.0f;
  };
  std::vector<Tile> tiles;
  /// Single active voxels set after the box (index, value), for sparse layouts a box cannot make.
  std::vector<std::pair<glm::ivec3, float>> voxels;
};

/// Writes the grids to `path` (not atomically; wrap in fs::writeAtomically for that).
/// Throws InputError naming the file and grid when a grid is malformed or writing fails.
void writeVdbRaw(const std::filesystem::path& path, const std::vector<VdbRawGrid>& grids,
                 VdbCompression compression = VdbCompression::Blosc);

/// Per-grid compression as stored in a VDB file: grid name → "blosc", "zip", "active-mask"
/// (inactive values masked, no codec) or "none". OpenVDB never applies ZIP to fog volumes and
/// level sets, so in a ZIP-compressed file those grids read "active-mask" while staggered and
/// unknown-class grids read "zip". Empty when the file has no grid offsets (streamed files).
/// Throws InputError naming the file when it cannot be read or is not a VDB file.
std::map<std::string, std::string> readVdbGridCompression(const std::filesystem::path& path);

}  // namespace plume::scene
