#pragma once
/// The scene: frame range, volume source, medium, cameras, lights, surfaces, background.
/// Parsed from a scene description (JSON, docs/formats.md), a builtin name, or the official
/// release's layout; algorithms take this typed struct, never JSON.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/light.h"
#include "scene/mesh.h"
#include "scene/volume.h"
#include "util/run_context.h"

namespace plume::scene {

/// How the medium scatters and emits.
struct Medium {
  glm::dvec3 albedo{0.9};  ///< single-scattering albedo (unless `albedoFromColorGrids`)
  /// The material reads the colour grids (color_r/g/b) as its scattering colour, as a Cycles
  /// Principled Volume does with a Blender fluid's `color` attribute: the albedo at a point is
  /// interp(c·ρ) / interp(ρ) of the stored grid c and the density ρ (Blender hands Cycles
  /// RGB = c·ρ with alpha ρ, and Cycles divides the interpolated colour by the interpolated
  /// alpha). Off: the colour grids are ignored, whatever the cache holds.
  bool albedoFromColorGrids = false;
  double g1 = 0.0;         ///< Henyey–Greenstein anisotropy of lobe 1, (-1, 1)
  double g2 = 0.0;         ///< lobe 2
  double gBlend = 0.0;     ///< weight of lobe 2 in [0,1] (0: single lobe g1)
  enum class Emission { None, Planck, CyclesBlackbody };
  Emission emission = Emission::None;
  double emissionScale = 1.0;  ///< multiplier of the emitted radiance
  /// Cycles-compatible mode: temperature (K) = blackbodyOffset + blackbodyScale × flame.
  std::string emissionChannel = "temperature";
  double blackbodyScale = 0.0;
  double blackbodyOffset = 0.0;
  /// Cycles-compatible mode: no emission where the channel value is at or below this.
  double emissionThreshold = 0.0;
};

/// Source of one surface's triangles per frame.
class SurfaceSource {
 public:
  virtual ~SurfaceSource() = default;
  virtual std::string describe() const = 0;
  /// World-space mesh at a frame (transform applied). Throws InputError naming file and frame.
  virtual TriangleMesh mesh(int frame) const = 0;
  virtual bool animated() const = 0;
};

struct Surface {
  std::string name;
  glm::dvec3 color{0.8};  ///< diffuse albedo, linear RGB
  int objectId = 1;       ///< 0 is the medium; surfaces count from 1
  std::shared_ptr<const SurfaceSource> source;
};

struct Scene {
  std::string name;
  std::string origin;  ///< "builtin:rising-smoke?res=64", a file path...
  int frameStart = 1;
  int frameEnd = 1;
  double fps = 24.0;

  std::shared_ptr<const VolumeSource> volume;  ///< null: no medium
  Medium medium;
  double extinctionScale = 1.0;  ///< σ_t = extinctionScale × density (world units⁻¹)
  CameraTrack camera;
  std::vector<LightTrack> lights;
  std::vector<Surface> surfaces;
  glm::dvec3 background{0.0};  ///< background radiance behind everything, linear RGB

  int frameCount() const { return frameEnd - frameStart + 1; }
  bool hasMedium() const { return volume != nullptr; }
  bool hasSurfaces() const { return !surfaces.empty(); }
};

/// Phase function value of the medium's (possibly two-lobe) Henyey–Greenstein blend for the
/// cosine between the incoming and outgoing directions; integrates to 1 over the sphere.
double phaseHG(double g, double cosTheta);

/// Opens a scene: `builtin:NAME[?k=v&...]`, a scene JSON file, or a folder holding scene.json.
/// Throws InputError (unknown builtin, bad option, bad file) or UsageError.
Scene openScene(const std::string& spec, const RunContext& ctx);

}  // namespace plume::scene
