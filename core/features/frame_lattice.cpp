#include <chrono>
#include <cmath>

#include <glm/gtc/constants.hpp>

#include "features/frame_stages.h"
#include "features/radiance.h"
#include "util/parallel.h"

// Stages 1 and 2 of the feature engine (frame_stages.h): the frame's volume, camera, lights and
// surfaces, then the node fields the pixel march reads.

namespace plume::features::detail {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// Light arriving at a point from a directed light, before any shadowing: direction of
/// propagation, distance to the light, and radiance (directional: irradiance; point: radiant
/// intensity, over r² when the light falls off).
struct Incident {
  glm::dvec3 propagation{0.0};
  double distance = 1e300;
  glm::dvec3 radiance{0.0};
};

Incident incident(const scene::Light& l, const glm::dvec3& x) {
  Incident in;
  if (l.type == scene::LightType::Point) {
    glm::dvec3 v = x - l.position;
    in.distance = glm::length(v);
    in.propagation = in.distance > 0.0 ? v / in.distance : glm::dvec3(0.0, 0.0, -1.0);
    in.radiance = l.radiance();
    if (l.inverseSquare) in.radiance /= std::max(in.distance * in.distance, 1e-12);
  } else {
    in.propagation = glm::normalize(l.direction);
    in.radiance = l.radiance();
  }
  return in;
}

/// Optical depth of a light's path blocked by a surface: beyond the cap (no light arrives).
constexpr float kBlockedDepth = 1e4f;

/// Sets `depth` to kBlockedDepth at the active nodes whose path to the light a surface blocks.
void occludeLight(const PreparedVolume& vol, const std::vector<std::uint32_t>& active, const scene::Light& light,
                  const Occluder& occluded, std::vector<float>& depth, const RunContext& ctx) {
  const glm::ivec3 dims = vol.dims;
  parallelFor(
      ctx, 0, std::int64_t(active.size()),
      [&](std::int64_t a) {
        const std::uint32_t n = active[std::size_t(a)];
        const int i = int(n % std::uint32_t(dims.x)), j = int((n / std::uint32_t(dims.x)) % std::uint32_t(dims.y)),
                  k = int(n / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
        const glm::dvec3 x = vol.nodeWorld(i, j, k);
        const Incident in = incident(light, x);
        if (occluded(x, -in.propagation, in.distance)) depth[n] = kBlockedDepth;
      },
      256);
}

/// The march's node sources: σ, temperature and emission at every node, and with `light` the
/// scattered radiance at the active ones (0 without: nothing reads it).
std::vector<NodeSource> buildSources(const PreparedVolume& vol, const NodeFields& nodes, const scene::Scene& scene,
                                     const FrameLights& lights, const glm::dvec3& cameraPos, bool light,
                                     const RunContext& ctx) {
  std::vector<NodeSource> src(std::size_t(vol.nodeCount()));
  const bool emit = !vol.emission.empty();
  for (std::size_t n = 0; n < src.size(); ++n) {
    src[n].sigma = vol.sigma[n];
    if (vol.hasTemperature) src[n].temperature = vol.temperature[n];
    if (!vol.blackbodyTemperature.empty())
      src[n].blackbody = vol.blackbodyTemperature[n];
    else if (emit)
      src[n].emission = vol.emission[n];
  }
  if (!light) return src;
  const glm::ivec3 dims = vol.dims;
  parallelFor(
      ctx, 0, std::int64_t(nodes.active.size()),
      [&](std::int64_t a) {
        std::uint32_t n = nodes.active[std::size_t(a)];
        int i = int(n % std::uint32_t(dims.x));
        int j = int((n / std::uint32_t(dims.x)) % std::uint32_t(dims.y));
        int k = int(n / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
        glm::dvec3 x = vol.nodeWorld(i, j, k);
        glm::dvec3 toEye = cameraPos - x;
        double len = glm::length(toEye);
        toEye = len > 0.0 ? toEye / len : glm::dvec3(0.0, 0.0, 1.0);
        glm::dvec3 in(0.0);
        for (std::size_t l = 0; l < lights.directed.size(); ++l) {
          Incident inc = incident(lights.directed[l], x);
          double phase = phaseTwoLobe(scene.medium, glm::dot(inc.propagation, toEye));
          in += inc.radiance * phase * std::exp(-double(nodes.lightDepth[l][n]));
        }
        if (!nodes.ambientVisibility.empty()) in += lights.ambient * double(nodes.ambientVisibility[n]);
        if (!nodes.scatteredEmission.empty()) in += glm::dvec3(nodes.scatteredEmission[n]);
        // With an albedo grid the march applies the albedo, σ-weighted between nodes.
        src[n].radiance = vol.albedo.empty() ? glm::vec3(glm::dvec3(vol.constantAlbedo) * in) : glm::vec3(in);
      },
      64);
  return src;
}

/// The light at the medium's nodes that the surface gather reads (MediumLight): per directed
/// light albedo × E_l × exp(−τ_l), and albedo × (world light × visibility + scattered emission).
MediumLight mediumLight(const PreparedVolume& vol, const NodeFields& nodes, const FrameLights& lights,
                        const RunContext& ctx) {
  MediumLight out;
  const std::size_t count = std::size_t(vol.nodeCount());
  const glm::ivec3 dims = vol.dims;
  for (std::size_t l = 0; l < lights.directed.size(); ++l) {
    const scene::Light& light = lights.directed[l];
    MediumLight::Directed d;
    d.point = light.type == scene::LightType::Point;
    d.propagation = glm::normalize(light.direction);
    d.position = light.position;
    d.reaching.assign(count, glm::vec3(0.0f));
    parallelFor(
        ctx, 0, std::int64_t(nodes.active.size()),
        [&](std::int64_t a) {
          const std::uint32_t n = nodes.active[std::size_t(a)];
          const int i = int(n % std::uint32_t(dims.x)), j = int((n / std::uint32_t(dims.x)) % std::uint32_t(dims.y)),
                    k = int(n / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
          const Incident in = incident(light, vol.nodeWorld(i, j, k));
          d.reaching[n] = glm::vec3(glm::dvec3(vol.albedoAt(n)) * in.radiance * std::exp(-double(nodes.lightDepth[l][n])));
        },
        256);
    out.directed.push_back(std::move(d));
  }
  if (!nodes.ambientVisibility.empty() || !nodes.scatteredEmission.empty()) {
    out.isotropic.assign(count, glm::vec3(0.0f));
    for (const std::uint32_t n : nodes.active) {
      glm::dvec3 s(0.0);
      if (!nodes.ambientVisibility.empty()) s += lights.ambient * double(nodes.ambientVisibility[n]);
      if (!nodes.scatteredEmission.empty()) s += glm::dvec3(nodes.scatteredEmission[n]);
      out.isotropic[n] = glm::vec3(glm::dvec3(vol.albedoAt(n)) * s);
    }
  }
  return out;
}

}  // namespace

SurfaceSet buildSurfaces(const scene::Scene& scene, int frame) {
  SurfaceSet s;
  for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
    const scene::Surface& surf = scene.surfaces[i];
    if (!surf.source) continue;
    scene::TriangleMesh m = surf.source->mesh(frame);
    s.curvature.append(scene::estimateCurvature(m));
    s.mesh.append(m);
    s.triangleSurface.insert(s.triangleSurface.end(), m.triangles.size(), int(i));
  }
  if (!s.mesh.triangles.empty()) {
    s.bvh = scene::Bvh(s.mesh);
    glm::dvec3 size = s.mesh.bounds().size();
    s.scale = std::max({size.x, size.y, size.z, 1e-6});
  }
  return s;
}

/// Vertex positions of the surfaces at `frame`, merged in buildSurfaces' order.
std::vector<glm::dvec3> mergedPositions(const scene::Scene& scene, int frame) {
  std::vector<glm::dvec3> out;
  for (const scene::Surface& surf : scene.surfaces) {
    if (!surf.source) continue;
    scene::TriangleMesh m = surf.source->mesh(frame);
    out.insert(out.end(), m.positions.begin(), m.positions.end());
  }
  return out;
}

FrameLights frameLights(const scene::Scene& scene, int frame) {
  FrameLights out;
  for (const scene::LightTrack& track : scene.lights) {
    scene::Light l = track.at(frame);
    if (l.type == scene::LightType::Ambient)
      out.ambient += l.radiance();
    else
      out.directed.push_back(l);
  }
  return out;
}

glm::dvec3 shadeSurface(const scene::Surface& surf, const glm::dvec3& x, const glm::dvec3& normal,
                        const glm::dvec3& geometric, const FrameLights& lights, const glm::dvec3& hemisphere,
                        const PreparedVolume& vol, const SurfaceSet& set, double stepVoxels) {
  glm::dvec3 sum(0.0);
  const double eps = 1e-6 * set.scale;
  for (const scene::Light& l : lights.directed) {
    Incident in = incident(l, x);
    glm::dvec3 toLight = -in.propagation;
    double cosine = glm::dot(normal, toLight);
    if (cosine <= 0.0) continue;
    scene::Ray shadowRay{x + geometric * eps, toLight};
    if (set.bvh.occluded(shadowRay, eps, in.distance)) continue;
    double tau = 0.0;
    if (!vol.empty()) {
      IndexRay r = vol.toIndex(shadowRay.origin, toLight);
      double t0, t1;
      if (vol.clip(r, 0.0, in.distance, &t0, &t1))
        tau = vol.opticalDepth(r, t0, t1, PreparedVolume::stepLength(r, stepVoxels));
    }
    sum += in.radiance * cosine * std::exp(-tau);
  }
  return surf.color * (sum / glm::pi<double>() + hemisphere);
}

void prepareFrame(FrameWork& w) {
  auto t = Clock::now();
  w.vol = std::make_shared<PreparedVolume>(prepareVolume(w.scene, w.volume, w.settings));
  w.out.timings.prepare = secondsSince(t);

  w.cam = featureCamera(w.scene, w.frame, w.settings);
  w.cam.validate("camera");
  w.camPos = w.cam.position();
  w.lights = frameLights(w.scene, w.frame);

  t = Clock::now();
  if (w.scene.hasSurfaces()) {
    w.surfaces = buildSurfaces(w.scene, w.frame);
    if (w.surfaces->mesh.triangles.empty()) w.surfaces.reset();
  }
  w.out.timings.surfaces = secondsSince(t);
  // Surfaces block the medium's light: the sun's, a point light's and the world's.
  if (w.surfaces)
    w.occluded = [&set = *w.surfaces](const glm::dvec3& x, const glm::dvec3& dir, double distance) {
      return set.bvh.occluded({x, dir}, 1e-6 * set.scale, distance);
    };
}

namespace {

/// Light optical depths (the surfaces' shadows included) and ambient visibility at the active
/// nodes: what the scattered radiance of the light pass needs.
void nodeLight(FrameWork& w) {
  const PreparedVolume& vol = *w.vol;
  NodeFields& nodes = *w.nodes;
  w.ctx.report(0.2, "shadows");
  auto t = Clock::now();
  for (const scene::Light& l : w.lights.directed) {
    nodes.lightDepth.push_back(lightOpticalDepth(vol, nodes.active, l, w.settings.nodeStepVoxels, w.ctx));
    if (w.occluded) occludeLight(vol, nodes.active, l, w.occluded, nodes.lightDepth.back(), w.ctx);
  }
  w.out.timings.shadows = secondsSince(t);
  if (w.lights.ambient != glm::dvec3(0.0)) {
    w.ctx.report(0.4, "ambient visibility");
    t = Clock::now();
    nodes.ambientVisibility = ambientVisibility(vol, nodes.active, w.settings.ambientDirections,
                                                w.settings.ambientStepVoxels, w.ctx, w.occluded);
    w.out.timings.ambient = secondsSince(t);
  }
}

/// What surfaces receive from their hemisphere: the world light through the medium, the
/// medium's light and other surfaces' (surface_light.h).
void surfaceGather(FrameWork& w) {
  const auto t = Clock::now();
  if (!w.vol->empty()) w.mediumLight = mediumLight(*w.vol, *w.nodes, w.lights, w.ctx);
  SurfaceRadiance bounce = [&w](const scene::RayHit& h, const scene::Ray& ray) {
    const SurfaceSet& set = *w.surfaces;
    const scene::Surface& surf = w.scene.surfaces[std::size_t(set.triangleSurface[h.triangle])];
    const glm::dvec3 x = ray.origin + h.t * ray.dir;
    const glm::dvec3 n = set.mesh.shadingNormal(h.triangle, h.barycentric, h.normal);
    return shadeSurface(surf, x, n, h.normal, w.lights, w.lights.ambient, *w.vol, set, w.settings.nodeStepVoxels);
  };
  w.gather.emplace(*w.vol, w.mediumLight, w.scene.medium, w.surfaces->bvh, 1e-6 * w.surfaces->scale,
                   w.lights.ambient, w.settings.surfaceLightDirections, w.settings.ambientStepVoxels,
                   std::move(bounce));
  w.out.timings.sources += secondsSince(t);
}

}  // namespace

void computeLattice(FrameWork& w) {
  const PreparedVolume& vol = *w.vol;
  NodeFields& nodes = *w.nodes;
  if (!vol.empty()) {
    w.ctx.report(0.0, "camera optical depth");
    if (w.plan.geometry()) {  // ψ = −T of the apparent normals and curvatures
      const auto t = Clock::now();
      nodes.cameraDepth =
          cameraOpticalDepth(vol, w.camPos, w.settings.nodeStepVoxels, w.ctx, w.settings.cameraRaysPerVoxel);
      w.out.timings.cameraDepth = secondsSince(t);
    }
    nodes.active = activeNodes(vol);
    if (w.plan.light) nodeLight(w);
  }

  const auto t = Clock::now();
  if (!vol.empty()) {
    // Cycles blackbody mode: emission scattered once, as Cycles renders it (volume_fields.h).
    if (w.plan.light)
      nodes.scatteredEmission = scatteredEmission(vol, nodes.active, w.scene.medium, w.camPos,
                                                  w.settings.ambientDirections, w.settings.ambientStepVoxels, w.ctx);
    w.src = buildSources(vol, nodes, w.scene, w.lights, w.camPos, w.plan.light, w.ctx);
  }
  w.out.timings.sources = secondsSince(t);
  if (w.surfaces && w.plan.light) surfaceGather(w);
}

}  // namespace plume::features::detail
