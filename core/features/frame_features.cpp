#include "features/frame_features.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <glm/gtc/constants.hpp>

#include "features/apparent_geometry.h"
#include "features/image_ops.h"
#include "features/march.h"
#include "features/radiance.h"
#include "features/silhouette.h"
#include "features/surface_light.h"
#include "scene/mesh.h"
#include "util/error.h"
#include "util/memory_budget.h"
#include "util/parallel.h"

namespace plume::features {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// σ_ε of eq. (16): the extinction of air, bounding the mean free path by 2000.
constexpr double kSigmaEpsilon = 1.0 / 2000.0;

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

/// Steps whose optical depth bound max(σ_start, σ_mid, σ_end)·Δ exceeds this are halved, so
/// the onset of a dense medium is found to a fraction of a step (surface limit, §4.4).
constexpr double kRefineOpticalDepth = 0.25;
constexpr int kMaxRefineDepth = 40;

/// The Blackman–Harris window on [0, 1] (Cycles' default pixel filter, over its width).
double blackmanHarris(double t) {
  const double a = 2.0 * glm::pi<double>() * t;
  return 0.35875 - 0.48829 * std::cos(a) + 0.14128 * std::cos(2.0 * a) - 0.01168 * std::cos(3.0 * a);
}

/// The offset in [−w/2, w/2] of quantile u ∈ [0, 1] of the Blackman–Harris filter of width w
/// (its inverse CDF, tabulated), so equally weighted samples at uniform u follow the filter.
double filterQuantile(double u, double width) {
  constexpr int kTable = 1024;
  static const std::vector<double> cdf = [] {
    std::vector<double> c(kTable + 1, 0.0);
    for (int i = 0; i < kTable; ++i) c[i + 1] = c[i] + blackmanHarris((i + 0.5) / kTable);
    for (double& v : c) v /= c[kTable];
    return c;
  }();
  const auto it = std::lower_bound(cdf.begin(), cdf.end(), u);
  const int i = std::clamp(int(it - cdf.begin()) - 1, 0, kTable - 1);
  const double f = cdf[i + 1] > cdf[i] ? (u - cdf[i]) / (cdf[i + 1] - cdf[i]) : 0.5;
  return ((i + f) / kTable - 0.5) * width;
}

/// Radical inverse in base b (Halton sequence).
double radicalInverse(int base, int i) {
  double inv = 1.0 / base, f = inv, r = 0.0;
  while (i > 0) {
    r += f * (i % base);
    i /= base;
    f *= inv;
  }
  return r;
}

/// The surfaces of a frame merged into one mesh with a BVH and per-corner curvature (estimated
/// on each surface's own mesh, so creases and welds never join two surfaces).
struct SurfaceSet {
  scene::TriangleMesh mesh;
  scene::Bvh bvh;
  scene::MeshCurvature curvature;
  std::vector<int> triangleSurface;  ///< merged triangle → index in scene.surfaces
  double scale = 1.0;                ///< size of the bounds, for ray offsets
};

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

/// Frame lights split into the ones with a direction and the summed ambient radiance.
struct FrameLights {
  std::vector<scene::Light> directed;
  glm::dvec3 ambient{0.0};
};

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

/// Ray positions within a pixel (0.5, 0.5 its centre) for `spp` rays: Halton (2, 3) points,
/// shifted so that their mean is the centre (an unshifted prefix is biased off-centre for
/// small counts, e.g. (0.375, 0.5) for two points) — over the pixel square (filterWidth 0),
/// or warped through the Blackman–Harris filter's quantiles over a square of that width.
std::vector<glm::dvec2> pixelOffsets(int spp, double filterWidth) {
  std::vector<glm::dvec2> offsets(std::size_t(spp), glm::dvec2(0.5));
  if (spp <= 1) return offsets;
  for (int s = 0; s < spp; ++s) {
    glm::dvec2 u(radicalInverse(2, s + 1), radicalInverse(3, s + 1));
    const double window = 2.0 * filterWidth;  // Cycles doubles the Blackman–Harris width
    offsets[std::size_t(s)] =
        filterWidth > 0.0 ? glm::dvec2(0.5) + glm::dvec2(filterQuantile(u.x, window), filterQuantile(u.y, window)) : u;
  }
  glm::dvec2 mean(0.0);
  for (const glm::dvec2& o : offsets) mean += o / double(spp);
  for (glm::dvec2& o : offsets) o += glm::dvec2(0.5) - mean;
  return offsets;
}

/// Change of the intensity to a neighbour, as a fraction of the frame's brightest pixel, above
/// which a pixel's footprint holds an edge.
constexpr float kEdgeContrast = 0.1f;

/// Pixels (y·W + x) where the surface hit differs from a neighbour's (8-neighbourhood), or the
/// intensity (its green channel, most of the luminance) by more than `contrast` of the frame's
/// brightest: where the pixel filter sees an edge — of a surface, or of a shadow.
std::vector<std::uint32_t> edgePixels(const std::vector<float>& green, const std::vector<std::uint8_t>& hit, int W,
                                      int H, float contrast) {
  std::vector<std::uint32_t> out;
  float peak = 0.0f;
  for (float g : green) peak = std::max(peak, g);
  const float step = contrast * peak;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t p = std::size_t(y) * W + x;
      bool edge = false;
      for (int dy = -1; dy <= 1 && !edge; ++dy)
        for (int dx = -1; dx <= 1 && !edge; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
          const std::size_t q = std::size_t(ny) * W + nx;
          edge = hit[q] != hit[p] || std::abs(green[q] - green[p]) > step;
        }
      if (edge) out.push_back(std::uint32_t(p));
    }
  return out;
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

/// Outgoing radiance of a diffuse surface point: albedo/π · Σ_l E_l (N·L) · T_medium · V_surface
/// plus albedo × `hemisphere`, the mean radiance arriving over the cosine-weighted hemisphere
/// (SurfaceGather: the world light through the medium, the medium's light, other surfaces).
/// `normal` shades (smooth or faceted), `geometric` offsets the shadow rays off the surface.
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

std::vector<NodeSource> buildSources(const PreparedVolume& vol, const NodeFields& nodes, const scene::Scene& scene,
                                     const FrameLights& lights, const glm::dvec3& cameraPos, const RunContext& ctx) {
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

/// Accumulated values of one pixel ray.
struct RaySample {
  glm::dvec3 rgb{0.0};
  double meanFreePath = 0.0;
  double temperature = 0.0;
  double transmittance = 1.0;
  bool surfaceHit = false;
  int objectId = 0;
  LineValues line{};  ///< 𝓘 of the LineIntegrands, component by component
};

}  // namespace

const std::vector<float>& FrameFeatures::channel(const std::string& name) const {
  auto it = channels.find(name);
  if (it == channels.end()) throw InternalError(fmt::format("feature channel '{}' was not computed", name));
  return it->second;
}

constexpr double kFeatureBytesPerPixel = 768.0;

scene::Camera featureCamera(const scene::Scene& scene, int frame, const FeatureSettings& settings) {
  scene::Camera cam = scene.camera.at(frame);
  const int w = settings.width;
  const double h = settings.height > 0 ? settings.height : std::max(1.0, std::round(double(w) * cam.height / cam.width));
  if (h > scene::kMaxImageSide)
    throw InputError(fmt::format("the feature images would be {}×{:.0f} pixels (the camera's {}×{} at width {}), over {} "
                                 "pixels a side; set the height too",
                                 w, h, cam.width, cam.height, w, scene::kMaxImageSide),
                     {.frame = frame, .key = "height"});
  cam.width = w;
  cam.height = int(h);
  // Measured: a frame's features take about 750 bytes per pixel at their peak (builtin:rising-smoke,
  // 512² to 2048²: 0.38, 0.96, 3.3 GB).
  memory::require(std::uint64_t(kFeatureBytesPerPixel * double(w) * h),
                  fmt::format("computing {}×{:.0f} feature images", w, h), {.frame = frame, .key = "width"});
  return cam;
}

FrameFeatures computeFrameFeatures(const scene::Scene& scene, int frame, const FeatureSettings& settings,
                                   const RunContext& ctx) {
  auto start = Clock::now();
  scene::VolumeFrame vf;
  vf.frame = frame;
  if (scene.hasMedium()) vf = scene.volume->load(frame, ctx);
  double load = secondsSince(start);
  FrameFeatures f = computeFrameFeatures(scene, vf, frame, settings, ctx);
  f.timings.load = load;
  f.timings.total += load;
  return f;
}

FrameFeatures computeFrameFeatures(const scene::Scene& scene, const scene::VolumeFrame& volume, int frame,
                                   const FeatureSettings& settings, const RunContext& ctx) {
  settings.validate();
  if (settings.renderScale < 1.0) {
    // Compute at the reduced size, then resize every channel to the output size.
    const scene::Camera full = featureCamera(scene, frame, settings);
    FeatureSettings low = settings;
    low.renderScale = 1.0;
    low.width = std::max(8, int(std::lround(full.width * settings.renderScale)));
    low.height = std::max(8, int(std::lround(full.height * settings.renderScale)));
    FrameFeatures f = computeFrameFeatures(scene, volume, frame, low, ctx);
    const auto t0 = Clock::now();
    const int lw = f.width, lh = f.height, W = full.width, H = full.height;
    for (auto& [name, values] : f.channels) {
      if (name == "object_id") {
        std::vector<float> nearest(std::size_t(W) * H);
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x)
            nearest[std::size_t(y) * W + x] =
                values[std::size_t(std::min(lh - 1, y * lh / H)) * lw + std::size_t(std::min(lw - 1, x * lw / W))];
        values = std::move(nearest);
        continue;
      }
      values = resizeBilinear(values, lw, lh, W, H);
      if (name == "mask")
        for (float& v : values) v = v >= 0.5f ? 1.0f : 0.0f;
      if (name == "intensity_l_gradient")  // per pixel of the output
        for (float& v : values) v *= float(double(lw) / W);
    }
    f.width = W;
    f.height = H;
    f.timings.screen += secondsSince(t0);
    f.timings.total += secondsSince(t0);
    return f;
  }
  const auto start = Clock::now();
  FrameFeatures out;
  out.frame = frame;

  auto t = Clock::now();
  auto vol = std::make_shared<PreparedVolume>(prepareVolume(scene, volume, settings));
  out.timings.prepare = secondsSince(t);

  const scene::Camera cam = featureCamera(scene, frame, settings);
  cam.validate("camera");
  const glm::dvec3 camPos = cam.position();
  const FrameLights lights = frameLights(scene, frame);

  t = Clock::now();
  std::optional<SurfaceSet> surfaces;
  if (scene.hasSurfaces()) {
    surfaces = buildSurfaces(scene, frame);
    if (surfaces->mesh.triangles.empty()) surfaces.reset();
  }
  out.timings.surfaces = secondsSince(t);
  // Surfaces block the medium's light: the sun's, a point light's and the world's.
  Occluder occluded;
  if (surfaces)
    occluded = [&set = *surfaces](const glm::dvec3& x, const glm::dvec3& dir, double distance) {
      return set.bvh.occluded({x, dir}, 1e-6 * set.scale, distance);
    };

  auto nodes = std::make_shared<NodeFields>();
  if (!vol->empty()) {
    ctx.report(0.0, "camera optical depth");
    t = Clock::now();
    nodes->cameraDepth = cameraOpticalDepth(*vol, camPos, settings.nodeStepVoxels, ctx, settings.cameraRaysPerVoxel);
    out.timings.cameraDepth = secondsSince(t);
    nodes->active = activeNodes(*vol);

    ctx.report(0.2, "shadows");
    t = Clock::now();
    for (const scene::Light& l : lights.directed) {
      nodes->lightDepth.push_back(lightOpticalDepth(*vol, nodes->active, l, settings.nodeStepVoxels, ctx));
      if (occluded) occludeLight(*vol, nodes->active, l, occluded, nodes->lightDepth.back(), ctx);
    }
    out.timings.shadows = secondsSince(t);

    if (lights.ambient != glm::dvec3(0.0)) {
      ctx.report(0.4, "ambient visibility");
      t = Clock::now();
      nodes->ambientVisibility =
          ambientVisibility(*vol, nodes->active, settings.ambientDirections, settings.ambientStepVoxels, ctx, occluded);
      out.timings.ambient = secondsSince(t);
    }
  }

  t = Clock::now();
  std::vector<NodeSource> src;
  if (!vol->empty()) {
    // Cycles blackbody mode: emission scattered once, as Cycles renders it (volume_fields.h).
    nodes->scatteredEmission = scatteredEmission(*vol, nodes->active, scene.medium, camPos, settings.ambientDirections,
                                                 settings.ambientStepVoxels, ctx);
    src = buildSources(*vol, *nodes, scene, lights, camPos, ctx);
  }
  out.timings.sources = secondsSince(t);

  // What surfaces receive from their hemisphere: the world light through the medium, the
  // medium's light and other surfaces' (surface_light.h).
  MediumLight medLight;
  std::optional<SurfaceGather> gather;
  if (surfaces) {
    t = Clock::now();
    if (!vol->empty()) medLight = mediumLight(*vol, *nodes, lights, ctx);
    SurfaceRadiance bounce = [&](const scene::RayHit& h, const scene::Ray& ray) {
      const scene::Surface& surf = scene.surfaces[std::size_t(surfaces->triangleSurface[h.triangle])];
      const glm::dvec3 x = ray.origin + h.t * ray.dir;
      const glm::dvec3 n = surfaces->mesh.shadingNormal(h.triangle, h.barycentric, h.normal);
      return shadeSurface(surf, x, n, h.normal, lights, lights.ambient, *vol, *surfaces, settings.nodeStepVoxels);
    };
    gather.emplace(*vol, medLight, scene.medium, surfaces->bvh, 1e-6 * surfaces->scale, lights.ambient,
                   settings.surfaceLightDirections, settings.ambientStepVoxels, std::move(bounce));
    out.timings.sources += secondsSince(t);
  }

  // Geometric and motion integrands (eqs. 11, 12, 14), marched with the built-in channels.
  t = Clock::now();
  const ViewFrame view(cam);
  LineIntegrands line;
  std::shared_ptr<const scene::DenseGrid> tGrid, tFiltered;
  const bool sharedFilter = settings.normalFilterVoxels == settings.curvatureFilterVoxels;
  if (!vol->empty()) {
    const std::vector<float> tNodes = nodeTransmittance(*nodes);
    tFiltered = std::make_shared<const scene::DenseGrid>(
        splineGrid(gaussianFilter(tNodes, vol->dims, settings.curvatureFilterVoxels, ctx), vol->dims));
    if (!sharedFilter)
      tGrid = std::make_shared<const scene::DenseGrid>(
          splineGrid(gaussianFilter(tNodes, vol->dims, settings.normalFilterVoxels, ctx), vol->dims));
  }
  int normalAt = 0, curvatureAt = 0;
  if (sharedFilter) {
    normalAt = line.add(makeGeometryIntegrand(tFiltered, vol->worldToIndex, view));
    curvatureAt = normalAt + 3;
  } else {
    normalAt = line.add(makeNormalIntegrand(tGrid, vol->worldToIndex, view));
    curvatureAt = line.add(makeCurvatureIntegrand(tFiltered, vol->worldToIndex));
  }
  out.timings.geometry = secondsSince(t);

  // Apparent relative velocity only where something can move on screen: the frame has velocity
  // (also when its medium is still vacuum, so a shot keeps one channel set), the camera moves,
  // or surfaces are seen while they move.
  t = Clock::now();
  bool animatedSurface = false;
  for (const scene::Surface& surf : scene.surfaces)
    animatedSurface = animatedSurface || (surf.source && surf.source->animated());
  // A medium moves on screen when it flows or when the camera moves (eq. 14 is relative to
  // the camera): a still medium under an orbiting camera has a velocity field too.
  const bool volumeMotion =
      scene.hasMedium() && ((volume.velocity && !volume.velocity->empty()) || scene.camera.animated());
  const bool surfaceMotion = surfaces && (animatedSurface || scene.camera.animated());
  const bool motion = volumeMotion || surfaceMotion;
  int velocityAt = -1;
  if (motion) {
    // Eq. (14) differences frame n → n+1; the last frame of a shot has no next frame, so it
    // uses n−1 → n (camera motion kept, unlike the released code's zero camera motion there).
    const bool lastFrame = scene.frameCount() > 1 && frame >= scene.frameEnd;
    const int fa = lastFrame ? frame - 1 : frame;
    const int fb = lastFrame || scene.frameCount() == 1 ? frame : frame + 1;
    MotionCameras cams{featureCamera(scene, fa, settings), featureCamera(scene, fb, settings),
                       1.0 / (scene.fps > 0.0 ? scene.fps : 24.0)};
    std::vector<glm::vec2> nodeVelocity;
    if (!vol->empty())
      nodeVelocity =
          nodeScreenVelocity(*vol, *nodes, volume.velocity ? &*volume.velocity : nullptr, cams, lastFrame, ctx);
    std::vector<glm::dvec3> posA, posB;
    if (surfaces) {
      posA = lastFrame ? (animatedSurface ? mergedPositions(scene, fa) : surfaces->mesh.positions)
                       : surfaces->mesh.positions;
      posB = lastFrame ? surfaces->mesh.positions
                       : (animatedSurface ? mergedPositions(scene, fb) : surfaces->mesh.positions);
    }
    velocityAt = line.add(
        makeVelocityIntegrand(std::move(nodeVelocity), vol->dims, cams, std::move(posA), std::move(posB), lastFrame));
  }
  out.timings.velocity = secondsSince(t);
  const int lineComponents = line.components();

  // Pixel rays.
  ctx.report(0.6, "line-of-sight integration");
  t = Clock::now();
  const int W = cam.width, H = cam.height;
  out.width = W;
  out.height = H;
  const std::size_t pixels = std::size_t(W) * H;
  const bool hasTemp = vol->hasTemperature;
  std::vector<float> ir(pixels), ig(pixels), ib(pixels), tr(pixels), mfp(pixels), mask(pixels), oid(pixels);
  std::vector<float> temp(hasTemp ? pixels : 0);
  std::vector<float> labL(pixels), labA(pixels), labB(pixels), tone(pixels);
  std::vector<std::vector<float>> lineOut(static_cast<std::size_t>(lineComponents), std::vector<float>(pixels));

  const int spp = settings.supersamples;
  const std::vector<glm::dvec2> offsets = pixelOffsets(spp, settings.filterWidth);
  const double term = settings.terminationTransmittance;
  const double step = settings.stepVoxels;

  auto traceSample = [&](double px, double py) {
    RaySample rs;
    scene::Ray ray = cam.ray(px, py);
    double tEnd = 1e300;
    std::optional<scene::RayHit> hit;
    if (surfaces) {
      hit = surfaces->bvh.intersect(ray, 1e-9, 1e300);
      if (hit) tEnd = hit->t;
    }
    double tau = 0.0, T = 1.0;
    bool terminated = false;
    if (!vol->empty()) {
      IndexRay r = vol->toIndex(ray.origin, ray.dir);
      double ta, tb;
      if (vol->clip(r, 0.0, tEnd, &ta, &tb)) {
        const double dt = PreparedVolume::stepLength(r, step);
        const glm::ivec3 dims = vol->dims;
        const double minLen = dt * 1e-12;
        const bool cycles = !vol->blackbodyTemperature.empty();
        const bool albedoGrid = !vol->albedo.empty();
        // One piece [s0, s1] of a step with σ at its ends known; returns false when the ray
        // terminates. Pieces whose optical depth bound is large are halved (dense onsets).
        auto piece = [&](auto&& self, double s0, double s1, double sig0, double sig1, int depth) -> bool {
          const double len = s1 - s0;
          const double mid = 0.5 * (s0 + s1);
          const glm::dvec3 p = r.origin + mid * r.dir;
          NodeSource v;
          float wsum = 0.0f;
          glm::vec3 scatter(0.0f);  // Σ w σ_n a_n, with an albedo grid
          forTrilinear(dims, p, [&](std::size_t n, float w) {
            const NodeSource& ns = src[n];
            wsum += w;
            v.sigma += w * ns.sigma;
            if (albedoGrid) scatter += (w * ns.sigma) * vol->albedo[n];
            v.radiance += w * ns.radiance;
            v.emission += w * ns.emission;
            v.blackbody += w * ns.blackbody;
            v.temperature += w * ns.temperature;
          });
          // Within half a voxel of the lattice border some corners lie outside: σ and emission
          // (per length) fade to 0 there, but the per-σ quantities — scattered radiance and
          // temperature — are averages over the corners that exist (edge extension), or a 300 K
          // border would read as colder. (The Cycles-mode blackbody temperature keeps Cycles'
          // fade to 0.)
          if (wsum > 0.0f && wsum < 0.9999f) {
            v.radiance /= wsum;
            v.temperature /= wsum;
          }
          if (albedoGrid) v.radiance *= v.sigma > 0.0f ? scatter / v.sigma : glm::vec3(0.0f);
          const double s = v.sigma;
          if (std::max({sig0, s, sig1}) * len > kRefineOpticalDepth && depth < kMaxRefineDepth && len > minLen) {
            if (!self(self, s0, mid, sig0, s, depth + 1)) return false;
            return self(self, mid, s1, s, sig1, depth + 1);
          }
          if (cycles && v.blackbody > 0.0f)
            v.emission = glm::vec3(cyclesBlackbodyEmission(v.blackbody, vol->blackbodyIntensity));
          const double dtau = s * len;
          const double absorbed = -std::expm1(-dtau);            // 1 − exp(−σΔ)
          const double perSigma = s > 0.0 ? absorbed / s : len;  // (1 − exp(−σΔ)) / σ
          rs.rgb += T * (absorbed * glm::dvec3(v.radiance) + perSigma * glm::dvec3(v.emission));
          rs.meanFreePath += T * absorbed / (s + kSigmaEpsilon);
          rs.temperature += T * absorbed * double(v.temperature);
          LineValues phi{};
          const bool lineSample = lineComponents > 0 && s > 0.0;
          if (lineSample) {
            line.sample(p, phi.data());
            for (int c = 0; c < lineComponents; ++c) rs.line[std::size_t(c)] += T * absorbed * phi[std::size_t(c)];
          }
          tau += dtau;
          T = std::exp(-tau);
          if (T < term) {
            // The rest of the ray (weight T) takes this sample's values: eq. (7) stays 1.
            rs.rgb += T * (glm::dvec3(v.radiance) + (s > 0.0 ? glm::dvec3(v.emission) / s : glm::dvec3(0.0)));
            rs.meanFreePath += T / (s + kSigmaEpsilon);
            rs.temperature += T * double(v.temperature);
            if (lineSample)
              for (int c = 0; c < lineComponents; ++c) rs.line[std::size_t(c)] += T * phi[std::size_t(c)];
            T = 0.0;
            terminated = true;
            return false;
          }
          return true;
        };
        double prevEnd = -1.0, prevSigma = 0.0;
        marchSteps(*vol, vol->macroActive, r, ta, tb, dt, [&](double s0, double s1, const glm::dvec3&) {
          double sig0 = s0 == prevEnd ? prevSigma : double(vol->sampleSigma(r.origin + s0 * r.dir));
          double sig1 = double(vol->sampleSigma(r.origin + s1 * r.dir));
          prevEnd = s1;
          prevSigma = sig1;
          return piece(piece, s0, s1, sig0, sig1, 0);
        });
      }
    }
    rs.transmittance = T;
    if (hit && !terminated) {
      rs.surfaceHit = true;
      const scene::Surface& surf = scene.surfaces[std::size_t(surfaces->triangleSurface[hit->triangle])];
      glm::dvec3 x = ray.origin + hit->t * ray.dir;
      const glm::dvec3 n = surfaces->mesh.shadingNormal(hit->triangle, hit->barycentric, hit->normal);
      rs.rgb += T * shadeSurface(surf, x, n, hit->normal, lights, gather->incoming(x, n, hit->normal), *vol,
                                 *surfaces, settings.nodeStepVoxels);
      rs.temperature += T * settings.surfaceTemperature;
      if (lineComponents > 0) {
        SurfacePoint sp{x, n, surfaces->mesh.triangles[hit->triangle], hit->barycentric};
        const glm::dvec2 k = surfaces->curvature.at(hit->triangle, hit->barycentric);
        // The estimate's mean curvature is signed for the winding normal; seen from the back
        // side the surface bends the other way.
        const bool front = glm::dot(surfaces->mesh.faceNormal(hit->triangle), hit->normal) >= 0.0;
        sp.gaussianCurvature = k.x;
        sp.meanCurvature = front ? k.y : -k.y;
        LineValues phi{};
        line.surface(sp, phi.data());
        for (int c = 0; c < lineComponents; ++c) rs.line[std::size_t(c)] += T * phi[std::size_t(c)];
      }
      if (T > 0.5) rs.objectId = surf.objectId;
      rs.transmittance = 0.0;
    } else if (hit) {
      rs.surfaceHit = true;
      rs.transmittance = 0.0;
    } else {
      rs.temperature += T * settings.backgroundTemperature;
    }
    return rs;
  };

  // Transmittance only, for the silhouette context margin: the same σ pieces, refinement and
  // termination as traceSample, so the margin continues the frame's transmittance channel.
  auto traceTransmittance = [&](double px, double py) -> double {
    const scene::Ray ray = cam.ray(px, py);
    if (surfaces && surfaces->bvh.occluded(ray, 1e-9, 1e300)) return 0.0;  // a hit counts 0
    if (vol->empty()) return 1.0;
    const IndexRay r = vol->toIndex(ray.origin, ray.dir);
    double ta, tb;
    if (!vol->clip(r, 0.0, 1e300, &ta, &tb)) return 1.0;
    const double dt = PreparedVolume::stepLength(r, step);
    const double minLen = dt * 1e-12;
    double tau = 0.0;
    bool terminated = false;
    auto piece = [&](auto&& self, double s0, double s1, double sig0, double sig1, int depth) -> bool {
      const double len = s1 - s0;
      const double mid = 0.5 * (s0 + s1);
      const double sm = double(vol->sampleSigma(r.origin + mid * r.dir));
      if (std::max({sig0, sm, sig1}) * len > kRefineOpticalDepth && depth < kMaxRefineDepth && len > minLen) {
        if (!self(self, s0, mid, sig0, sm, depth + 1)) return false;
        return self(self, mid, s1, sm, sig1, depth + 1);
      }
      tau += sm * len;
      if (std::exp(-tau) < term) {
        terminated = true;
        return false;
      }
      return true;
    };
    double prevEnd = -1.0, prevSigma = 0.0;
    marchSteps(*vol, vol->macroActive, r, ta, tb, dt, [&](double s0, double s1, const glm::dvec3&) {
      const double sig0 = s0 == prevEnd ? prevSigma : double(vol->sampleSigma(r.origin + s0 * r.dir));
      const double sig1 = double(vol->sampleSigma(r.origin + s1 * r.dir));
      prevEnd = s1;
      prevSigma = sig1;
      return piece(piece, s0, s1, sig0, sig1, 0);
    });
    return terminated ? 0.0 : std::exp(-tau);
  };

  std::vector<std::uint8_t> hitAt(pixels, 0);  // a ray of the pixel hit a surface
  // One pixel from the rays at `offs`, written into the channels.
  auto shadePixel = [&](int x, int y, const std::vector<glm::dvec2>& offs) {
    {
      const int spp = int(offs.size());
      glm::dvec3 rgb(0.0);
      double m = 0.0, c = 0.0, T = 0.0;
      bool anyHit = false;
      int id = 0;
      LineValues lineSum{};
      for (int s = 0; s < spp; ++s) {
        RaySample rs = traceSample(x + offs[std::size_t(s)].x, double(y) + offs[std::size_t(s)].y);
        rgb += rs.rgb;
        m += rs.meanFreePath;
        c += rs.temperature;
        T += rs.transmittance;
        anyHit = anyHit || rs.surfaceHit;
        if (s == 0) id = rs.objectId;
        for (int c = 0; c < lineComponents; ++c) lineSum[std::size_t(c)] += rs.line[std::size_t(c)];
      }
      const double inv = 1.0 / spp;
      rgb *= inv;
      T *= inv;
      std::size_t p = std::size_t(y) * W + x;
      auto finite = [](double v) {
        return float(
            std::clamp(v, -double(std::numeric_limits<float>::max()), double(std::numeric_limits<float>::max())));
      };
      ir[p] = finite(rgb.r);
      ig[p] = finite(rgb.g);
      ib[p] = finite(rgb.b);
      tr[p] = float(T);
      mfp[p] = float(std::clamp(m * inv, 0.0, 1.0 / kSigmaEpsilon));
      if (hasTemp) temp[p] = finite(c * inv);
      mask[p] = (1.0 - T > settings.maskThreshold || anyHit) ? 1.0f : 0.0f;
      hitAt[p] = anyHit ? 1 : 0;
      oid[p] = float(id);
      glm::dvec3 lab = linearRgbToLab(glm::dvec3(ir[p], ig[p], ib[p]));
      labL[p] = finite(lab.x);
      labA[p] = finite(lab.y);
      labB[p] = finite(lab.z);
      tone[p] = float(toneMapLightness(lab.x));
      for (int c = 0; c < lineComponents; ++c) lineOut[std::size_t(c)][p] = finite(lineSum[std::size_t(c)] * inv);
    }
  };
  parallelFor(ctx, 0, H, [&](std::int64_t y) {
    for (int x = 0; x < W; ++x) shadePixel(x, int(y), offsets);
  });
  // Adaptive: pixels whose footprint holds an edge — the surface hit or the intensity changes to
  // a neighbour — traced again with more rays over the filter.
  if (settings.adaptiveSamples > spp) {
    const std::vector<std::uint32_t> edges = edgePixels(ig, hitAt, W, H, kEdgeContrast);
    const std::vector<glm::dvec2> dense = pixelOffsets(settings.adaptiveSamples, settings.filterWidth);
    parallelFor(ctx, 0, std::int64_t(edges.size()), [&](std::int64_t i) {
      shadePixel(int(edges[std::size_t(i)] % std::uint32_t(W)), int(edges[std::size_t(i)] / std::uint32_t(W)), dense);
    }, 16);
    out.adaptivePixels = edges.size();
  }
  out.timings.march = secondsSince(t);

  out.channels["intensity_r"] = std::move(ir);
  out.channels["intensity_g"] = std::move(ig);
  out.channels["intensity_b"] = std::move(ib);
  out.channels["intensity_l"] = std::move(labL);
  out.channels["intensity_astar"] = std::move(labA);
  out.channels["intensity_bstar"] = std::move(labB);
  out.channels["intensity_l_tonemapped"] = std::move(tone);
  out.channels["transmittance"] = std::move(tr);
  out.channels["mean_free_path"] = std::move(mfp);
  if (hasTemp) out.channels["temperature"] = std::move(temp);
  out.channels["mask"] = std::move(mask);
  out.channels["object_id"] = std::move(oid);
  out.channels["apparent_normal_x"] = std::move(lineOut[std::size_t(normalAt)]);
  out.channels["apparent_normal_y"] = std::move(lineOut[std::size_t(normalAt + 1)]);
  out.channels["apparent_normal_z"] = std::move(lineOut[std::size_t(normalAt + 2)]);
  out.channels["gaussian_curvature"] = std::move(lineOut[std::size_t(curvatureAt)]);
  out.channels["mean_curvature"] = std::move(lineOut[std::size_t(curvatureAt + 1)]);
  if (velocityAt >= 0) {
    std::vector<float> u = std::move(lineOut[std::size_t(velocityAt)]);
    std::vector<float> v = std::move(lineOut[std::size_t(velocityAt + 1)]);
    std::vector<float> norm(pixels);
    for (std::size_t p = 0; p < pixels; ++p)
      norm[p] = float(std::min(std::hypot(double(u[p]), double(v[p])), double(std::numeric_limits<float>::max())));
    out.channels["apparent_relative_velocity_u"] = std::move(u);
    out.channels["apparent_relative_velocity_v"] = std::move(v);
    out.channels["apparent_relative_velocity_norm"] = std::move(norm);
  }
  // Image-space channels (§5.2.1, §5.2.8): distance from silhouettes over the transmittance
  // level sets, and the magnitude of the tone-mapped lightness gradient.
  t = Clock::now();
  SilhouetteSettings silhouette;
  silhouette.thresholds = settings.silhouetteThresholds;
  const int marginX = int(std::lround(0.5 * (settings.silhouetteContext - 1.0) * W));
  const int marginY = int(std::lround(0.5 * (settings.silhouetteContext - 1.0) * H));
  if (marginX > 0 || marginY > 0) {
    // Context image (spec §4.4): the frame's transmittance in the centre, the margin marched on
    // a grid of `pitch` pixels (grid point (i, j) at context pixel (i·pitch, j·pitch)) and
    // interpolated bilinearly.
    const auto tc = Clock::now();
    const int cw = W + 2 * marginX, ch = H + 2 * marginY;
    const int pitch = settings.silhouetteContextPitch;
    const int gw = (cw - 1) / pitch + 2, gh = (ch - 1) / pitch + 2;
    auto inFrame = [&](int cx, int cy) {
      return cx >= marginX && cx < marginX + W && cy >= marginY && cy < marginY + H;
    };
    std::vector<unsigned char> needed(std::size_t(gw) * gh, 0);
    for (int cy = 0; cy < ch; ++cy)
      for (int cx = 0; cx < cw; ++cx) {
        if (inFrame(cx, cy)) continue;
        const int gx = cx / pitch, gy = cy / pitch;
        for (int j = 0; j < 2; ++j)
          for (int i = 0; i < 2; ++i) needed[std::size_t(gy + j) * gw + gx + i] = 1;
      }
    std::vector<float> grid(needed.size(), 1.0f);
    parallelFor(ctx, 0, gh, [&](std::int64_t gy) {
      for (int gx = 0; gx < gw; ++gx) {
        const std::size_t g = std::size_t(gy) * gw + gx;
        if (!needed[g]) continue;
        // Frame pixel coordinates of the grid point's pixel (outside [0, W) × [0, H) mostly).
        const double px = double(gx * pitch - marginX), py = double(gy * pitch - marginY);
        double sum = 0.0;
        for (int k = 0; k < spp; ++k)
          sum += traceTransmittance(px + offsets[std::size_t(k)].x, py + offsets[std::size_t(k)].y);
        grid[g] = float(sum / spp);
      }
    });
    const std::vector<float>& frameT = out.channel("transmittance");
    std::vector<float> context(std::size_t(cw) * ch);
    for (int cy = 0; cy < ch; ++cy)
      for (int cx = 0; cx < cw; ++cx) {
        float v;
        if (inFrame(cx, cy)) {
          v = frameT[std::size_t(cy - marginY) * W + (cx - marginX)];
        } else {
          const int gx = cx / pitch, gy = cy / pitch;
          const float fx = float(cx - gx * pitch) / float(pitch), fy = float(cy - gy * pitch) / float(pitch);
          const std::size_t g = std::size_t(gy) * gw + gx;
          const float a = grid[g], b = grid[g + 1], c = grid[g + std::size_t(gw)], d = grid[g + std::size_t(gw) + 1];
          // Equal corners stay exact (a vacuum margin is exactly 1, see silhouetteDistanceInFrame).
          v = a == b && a == c && a == d ? a
                                         : (1.0f - fy) * ((1.0f - fx) * a + fx * b) + fy * ((1.0f - fx) * c + fx * d);
        }
        context[std::size_t(cy) * cw + cx] = v;
      }
    out.timings.contextMarch = secondsSince(tc);
    out.channels["silhouette_distance"] = silhouetteDistanceInFrame(context, cw, ch, W, H, silhouette, ctx);
  } else {
    out.channels["silhouette_distance"] = silhouetteDistance(out.channel("transmittance"), W, H, silhouette, ctx);
  }
  out.channels["intensity_l_gradient"] = vectorNorm(bsplineGradient(out.channel("intensity_l_tonemapped"), W, H, ctx));
  out.timings.screen = secondsSince(t);
  out.volume = vol;
  out.nodes = nodes;
  out.timings.total = secondsSince(start);
  ctx.report(1.0, "features");
  return out;
}

}  // namespace plume::features
