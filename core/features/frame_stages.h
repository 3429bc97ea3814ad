#pragma once
/// The stages of computeFrameFeatures (frame_features.h), internal to the feature engine. One
/// FrameWork holds a frame's state as the stages build it up, in order:
///
///   1. prepareFrame        σ, albedo, emission and the macro grid; the camera, lights, surfaces
///   2. computeLattice      node fields: camera and light optical depths, ambient visibility,
///                          scattered emission, node sources, the surfaces' gather
///   3. buildIntegrands     the geometric and motion line integrands (eqs. 11, 12, 14)
///   4. marchPixels         pixel rays (𝓘 of eq. 8) and the per-pixel channels
///   5. screenPasses        image-space channels: distance from silhouettes, lightness gradient
///
/// Each stage runs only the work the FeaturePlan asks for (feature_request.h) and records its
/// wall time in the frame's StageTimings.
#include <memory>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "features/apparent_geometry.h"
#include "features/feature_request.h"
#include "features/frame_features.h"
#include "features/surface_light.h"
#include "features/volume_fields.h"
#include "scene/mesh.h"
#include "scene/scene.h"

namespace plume::features::detail {

/// What the pixel march reads at a node. Scattered radiance and temperature are interpolated
/// as values and multiplied by the interpolated σ (so active vacuum nodes next to the medium
/// give the limiting surface its light); emission is already a coefficient per unit length.
struct NodeSource {
  float sigma = 0.0f;
  glm::vec3 radiance{0.0f};  ///< albedo × in-scattered radiance (eq. 10, scattering part)
  glm::vec3 emission{0.0f};  ///< emission coefficient (Planck mode)
  float blackbody = 0.0f;    ///< blackbody temperature, K (Cycles mode)
  float temperature = 0.0f;  ///< Kelvin
};

/// The surfaces of a frame merged into one mesh with a BVH and per-corner curvature (estimated
/// on each surface's own mesh, so creases and welds never join two surfaces).
struct SurfaceSet {
  scene::TriangleMesh mesh;
  scene::Bvh bvh;
  scene::MeshCurvature curvature;
  std::vector<int> triangleSurface;  ///< merged triangle → index in scene.surfaces
  double scale = 1.0;                ///< size of the bounds, for ray offsets
};

/// Frame lights split into the ones with a direction and the summed ambient radiance.
struct FrameLights {
  std::vector<scene::Light> directed;
  glm::dvec3 ambient{0.0};
};

/// A frame's state through the stages. Not copyable: the surface gather refers to its members.
struct FrameWork {
  FrameWork(const scene::Scene& scene, const scene::VolumeFrame& volume, int frame, const FeatureSettings& settings,
            const FeaturePlan& plan, const RunContext& ctx, FrameFeatures& out)
      : scene(scene), volume(volume), frame(frame), settings(settings), plan(plan), ctx(ctx), out(out) {}
  FrameWork(const FrameWork&) = delete;
  FrameWork& operator=(const FrameWork&) = delete;

  const scene::Scene& scene;
  const scene::VolumeFrame& volume;
  const int frame;
  const FeatureSettings& settings;
  const FeaturePlan& plan;
  const RunContext& ctx;
  FrameFeatures& out;

  // 1. prepareFrame
  std::shared_ptr<PreparedVolume> vol;
  scene::Camera cam;
  glm::dvec3 camPos{0.0};
  FrameLights lights;
  std::optional<SurfaceSet> surfaces;
  Occluder occluded;  ///< surfaces blocking the medium's light (empty without surfaces)

  // 2. computeLattice
  std::shared_ptr<NodeFields> nodes = std::make_shared<NodeFields>();
  std::vector<NodeSource> src;
  MediumLight mediumLight;
  std::optional<SurfaceGather> gather;  ///< what surfaces receive from their hemisphere (light pass)

  // 3. buildIntegrands
  LineIntegrands line;
  int normalAt = -1, curvatureAt = -1, velocityAt = -1;  ///< first component of each, −1: none
};

void prepareFrame(FrameWork& w);
void computeLattice(FrameWork& w);
void buildIntegrands(FrameWork& w);
void marchPixels(FrameWork& w);
void screenPasses(FrameWork& w);

/// Ray positions within a pixel (pixel_march.cpp).
std::vector<glm::dvec2> pixelOffsets(int spp, double filterWidth);
/// Transmittance of the ray through frame pixel (px, py), a surface hit counting 0.
double traceTransmittance(const FrameWork& w, double px, double py);

// Lighting helpers shared by the stages (frame_lattice.cpp).
SurfaceSet buildSurfaces(const scene::Scene& scene, int frame);
/// Vertex positions of the surfaces at `frame`, merged in buildSurfaces' order.
std::vector<glm::dvec3> mergedPositions(const scene::Scene& scene, int frame);
FrameLights frameLights(const scene::Scene& scene, int frame);
/// Outgoing radiance of a diffuse surface point: albedo/π · Σ_l E_l (N·L) · T_medium · V_surface
/// plus albedo × `hemisphere`, the mean radiance arriving over the cosine-weighted hemisphere
/// (SurfaceGather: the world light through the medium, the medium's light, other surfaces).
/// `normal` shades (smooth or faceted), `geometric` offsets the shadow rays off the surface.
glm::dvec3 shadeSurface(const scene::Surface& surf, const glm::dvec3& x, const glm::dvec3& normal,
                        const glm::dvec3& geometric, const FrameLights& lights, const glm::dvec3& hemisphere,
                        const PreparedVolume& vol, const SurfaceSet& set, double stepVoxels);

}  // namespace plume::features::detail
