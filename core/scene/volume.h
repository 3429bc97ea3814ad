#pragma once
/// One frame of volumetric data in canonical channels, and the sources that produce frames
/// (VDB sequences, HDF5 volumes, builtin simulations, analytic media).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scene/grid.h"
#include "util/run_context.h"

namespace plume::scene {

/// Canonical channel names. Every source maps its grids onto these.
namespace channel {
inline constexpr const char* kDensity = "density";          ///< extinction density (before extinction scale)
inline constexpr const char* kTemperature = "temperature";  ///< Kelvin after the unit mapping
inline constexpr const char* kFlame = "flame";
inline constexpr const char* kFuel = "fuel";
inline constexpr const char* kColorR = "color_r";  ///< albedo colour grids (0..1)
inline constexpr const char* kColorG = "color_g";
inline constexpr const char* kColorB = "color_b";
inline constexpr const char* kVelocity = "velocity";  ///< vector, world units per second
}  // namespace channel

/// Unit mapping from file values to Plume's units.
struct VolumeUnits {
  double velocityScale = 1.0;      ///< file velocity × this = world units per second
  double temperatureScale = 1.0;   ///< Kelvin = temperatureOffset + temperatureScale × file value
  double temperatureOffset = 0.0;  ///< Kelvin
  double extinctionScale = 1.0;    ///< extinction σ_t = extinctionScale × density (per world unit)
};

/// What to do with NaN/Inf voxels found in a file.
enum class NonFinitePolicy {
  Error,  ///< refuse the frame, naming count and first location (default)
  Zero,   ///< replace by 0 and warn
  Clamp,  ///< replace by the nearest finite bound of the grid and warn
};

/// Active voxels far from the rest of a grid — a stray voxel or leaf from one flipped bit, a
/// particle left behind by a solver — would make the box densified around the medium many times
/// larger than the medium. A group of active voxels (neighbours closer than 8 voxels) that holds
/// under `fraction` of the grid's active voxels and lies outside the box of the larger groups
/// grown by a quarter of its size on each side is an outlier.
struct OutlierOptions {
  enum class Policy {
    Clip,   ///< leave outliers out of the densified box and warn, naming them (default)
    Keep,   ///< densify the whole active box (within the memory budget)
    Error,  ///< refuse the frame, naming them
  };
  Policy policy = Policy::Clip;
  double fraction = 0.02;
};

/// One frame of volume data; scalars keyed by canonical channel name.
struct VolumeFrame {
  int frame = 0;
  std::map<std::string, DenseGrid> scalars;
  std::optional<VectorGrid> velocity;  ///< cell-centred, world units per second

  const DenseGrid* find(const std::string& name) const {
    auto it = scalars.find(name);
    return it == scalars.end() ? nullptr : &it->second;
  }
  bool has(const std::string& name) const { return find(name) != nullptr || (name == channel::kVelocity && velocity); }
};

/// Description of one stored grid, for `plume-cli info`.
struct GridInfo {
  std::string name;                      ///< name in the file
  std::string channel;                   ///< canonical channel it maps to ("" if unmapped)
  std::string type;                      ///< "float", "vec3", ...
  std::string gridClass;                 ///< "fog volume", "staggered", "level set", "unknown"
  std::string storage;                   ///< e.g. "half, blosc" (when known)
  glm::ivec3 indexMin{0}, indexMax{-1};  ///< active voxel index bbox (inclusive)
  Box3 worldBounds;
  glm::dvec3 voxelSize{0.0};
  double min = 0.0, max = 0.0;  ///< over active values (vector grids: per-component extremes in minVec/maxVec)
  glm::dvec3 minVec{0.0}, maxVec{0.0};
  std::int64_t activeVoxels = 0;
  std::int64_t nonFinite = 0;
  std::int64_t outlierVoxels = 0;  ///< active voxels loading leaves out (OutlierOptions)
  int outlierGroups = 0;
};

/// Describes a dense grid for `info`: voxels whose value differs from the background count as
/// active (their index box and world box, finite min/max over them, non-finite count).
GridInfo describeDenseGrid(const std::string& name, const std::string& channel, const DenseGrid& grid,
                           const std::string& gridClass, const std::string& storage);

/// The same for a vector grid: min/max are of the vector length, minVec/maxVec per component;
/// non-zero vectors count as active.
GridInfo describeVectorGrid(const std::string& name, const std::string& channel, const VectorGrid& grid,
                            const std::string& gridClass, const std::string& storage);

/// Produces volume frames. Implementations are thread-safe for concurrent load() calls.
class VolumeSource {
 public:
  virtual ~VolumeSource() = default;
  /// Short human description ("VDB sequence /x/smoke_####.vdb").
  virtual std::string describe() const = 0;
  /// Loads one frame in canonical channels and Plume units. Throws InputError naming file/frame.
  virtual VolumeFrame load(int frame, const RunContext& ctx) const = 0;
  /// Raw grid descriptions for one frame (as stored, before unit mapping).
  virtual std::vector<GridInfo> inspect(int frame, const RunContext& ctx) const = 0;
  /// Canonical channels this source provides.
  virtual std::vector<std::string> channels() const = 0;
};

}  // namespace plume::scene
