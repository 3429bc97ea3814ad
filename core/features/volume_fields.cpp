#include "features/volume_fields.h"

#include <atomic>

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <glm/gtc/constants.hpp>

#include "features/march.h"
#include "features/radiance.h"
#include "util/error.h"
#include "util/log.h"
#include "util/parallel.h"

namespace plume::features {

namespace {

bool sameLattice(const scene::DenseGrid& a, const scene::DenseGrid& b) {
  if (a.dims() != b.dims()) return false;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (std::abs(a.indexToWorld()[c][r] - b.indexToWorld()[c][r]) > 1e-9 * (1.0 + std::abs(a.indexToWorld()[c][r])))
        return false;
  return true;
}

/// Values of `grid` at the nodes of `vol` (copied when it shares the lattice, trilinear
/// resampling otherwise). Throws InputError for non-finite values.
std::vector<float> onLattice(const PreparedVolume& vol, const scene::DenseGrid& grid, const scene::DenseGrid& density,
                             const std::string& name, int frame) {
  std::vector<float> out;
  if (sameLattice(grid, density)) {
    out = grid.data();
  } else {
    out.resize(std::size_t(vol.nodeCount()));
    glm::dmat4 m = grid.worldToIndex() * vol.indexToWorld;
    for (int k = 0; k < vol.dims.z; ++k)
      for (int j = 0; j < vol.dims.y; ++j)
        for (int i = 0; i < vol.dims.x; ++i)
          out[vol.index(i, j, k)] = grid.sampleTrilinear(glm::dvec3(m * glm::dvec4(i, j, k, 1.0)));
  }
  for (float v : out)
    if (!std::isfinite(v)) throw InputError("grid holds non-finite values", {.frame = frame, .grid = name});
  return out;
}

void buildMacroGrids(PreparedVolume& v) {
  const int b = kMacroBlock;
  v.macroDims = (v.dims + 1 + (b - 1)) / b;
  std::size_t count = std::size_t(v.macroDims.x) * v.macroDims.y * v.macroDims.z;
  v.macroSigma.assign(count, 0.0f);
  v.macroActive.assign(count, 0.0f);
  // Samples in macro cell m (index coordinate in [m·b − 1, (m+1)·b − 1)) touch nodes
  // m·b − 1 … (m+1)·b − 1, so node n feeds cells n/b … (n+1)/b.
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        std::size_t n = v.index(i, j, k);
        float s = v.sigma[n];
        float a = s;
        if (!v.emission.empty()) a += v.emission[n].x + v.emission[n].y + v.emission[n].z;
        if (a <= 0.0f) continue;
        glm::ivec3 node(i, j, k);
        glm::ivec3 lo = node / b;
        glm::ivec3 hi = glm::min((node + 1) / b, v.macroDims - 1);
        for (int mz = lo.z; mz <= hi.z; ++mz)
          for (int my = lo.y; my <= hi.y; ++my)
            for (int mx = lo.x; mx <= hi.x; ++mx) {
              std::size_t m = (std::size_t(mz) * v.macroDims.y + my) * v.macroDims.x + mx;
              v.macroSigma[m] = std::max(v.macroSigma[m], s);
              v.macroActive[m] = std::max(v.macroActive[m], a);
            }
      }
}

}  // namespace

IndexRay PreparedVolume::toIndex(const glm::dvec3& o, const glm::dvec3& d) const {
  IndexRay r;
  r.origin = glm::dvec3(worldToIndex * glm::dvec4(o, 1.0));
  r.dir = glm::dmat3(worldToIndex) * d;
  return r;
}

double PreparedVolume::stepLength(const IndexRay& r, double voxels) {
  double speed = glm::length(r.dir);
  return speed > 0.0 ? voxels / speed : 1e300;
}

bool PreparedVolume::clip(const IndexRay& r, double tMin, double tMax, double* t0, double* t1) const {
  return clipIndexBox(r, glm::dvec3(-1.0), glm::dvec3(dims), tMin, tMax, t0, t1);
}

float PreparedVolume::sampleSigma(const glm::dvec3& p) const {
  float s = 0.0f;
  forTrilinear(dims, p, [&](std::size_t n, float w) { s += w * sigma[n]; });
  return s;
}

double PreparedVolume::opticalDepth(const IndexRay& r, double t0, double t1, double step, double cap) const {
  double tau = 0.0;
  marchSteps(*this, macroSigma, r, t0, t1, step, [&](double s0, double s1, const glm::dvec3& p) {
    tau += double(sampleSigma(p)) * (s1 - s0);
    return tau < cap;
  });
  return tau;
}

PreparedVolume prepareVolume(const scene::Scene& scene, const scene::VolumeFrame& frame,
                             const FeatureSettings& settings) {
  PreparedVolume v;
  v.constantAlbedo = glm::vec3(glm::clamp(scene.medium.albedo, glm::dvec3(0.0), glm::dvec3(1.0)));
  const scene::DenseGrid* density = scene.hasMedium() ? frame.find(scene::channel::kDensity) : nullptr;
  if (!density || density->empty()) return v;

  v.dims = density->dims();
  v.indexToWorld = density->indexToWorld();
  v.worldToIndex = density->worldToIndex();
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 corner((c & 1) ? v.dims.x : -1.0, (c & 2) ? v.dims.y : -1.0, (c & 4) ? v.dims.z : -1.0);
    v.worldBounds.extend(glm::dvec3(v.indexToWorld * glm::dvec4(corner, 1.0)));
  }

  const double scale = scene.extinctionScale;
  const std::size_t count = std::size_t(v.nodeCount());
  v.sigma.resize(count);
  const std::vector<float>& d = density->data();
  for (std::size_t n = 0; n < count; ++n) {
    if (!std::isfinite(d[n]))
      throw InputError("density holds non-finite values", {.frame = frame.frame, .grid = "density"});
    double s = std::max(0.0, double(d[n])) * scale;
    v.sigma[n] = float(std::min(s, double(std::numeric_limits<float>::max()) * 1e-8));
    v.maxSigma = std::max(v.maxSigma, double(v.sigma[n]));
  }

  // Albedo from the colour grids, when the material reads them (scene::Medium): the stored
  // value at each node; between nodes the march weights it by σ, giving Cycles'
  // interp(c·ρ) / interp(ρ).
  const scene::DenseGrid* cr = frame.find(scene::channel::kColorR);
  const scene::DenseGrid* cg = frame.find(scene::channel::kColorG);
  const scene::DenseGrid* cb = frame.find(scene::channel::kColorB);
  if (settings.useColorGrids && scene.medium.albedoFromColorGrids && cr && cg && cb) {
    std::vector<float> ch[3] = {onLattice(v, *cr, *density, "color_r", frame.frame),
                                onLattice(v, *cg, *density, "color_g", frame.frame),
                                onLattice(v, *cb, *density, "color_b", frame.frame)};
    v.albedo.resize(count);
    for (std::size_t n = 0; n < count; ++n)
      for (int c = 0; c < 3; ++c) v.albedo[n][c] = std::clamp(ch[c][n], 0.0f, 1.0f);
  }

  // Temperature in Kelvin (the source's unit mapping already applied).
  if (const scene::DenseGrid* tg = frame.find(scene::channel::kTemperature)) {
    v.temperature = onLattice(v, *tg, *density, "temperature", frame.frame);
    v.hasTemperature = true;
  }

  const scene::Medium& m = scene.medium;
  if (m.emission == scene::Medium::Emission::Planck && v.hasTemperature) {
    // Absorbed fraction (1 − α) times Planck radiance, once per node (spec §5.1 counts it
    // once per light; Plume counts it once, as eq. 10 does): ε = σ (1 − α) B · scale.
    v.emission.resize(count);
    for (std::size_t n = 0; n < count; ++n) {
      glm::vec3 a = v.albedoAt(n);
      glm::dvec3 e;
      for (int c = 0; c < 3; ++c)
        e[c] = double(v.sigma[n]) * (1.0 - a[c]) * planckRadiance(kPlanckLambda[c], v.temperature[n]) * m.emissionScale;
      v.emission[n] = glm::vec3(e);
    }
  } else if (m.emission == scene::Medium::Emission::CyclesBlackbody) {
    if (const scene::DenseGrid* eg = frame.find(m.emissionChannel)) {
      std::vector<float> ch = onLattice(v, *eg, *density, m.emissionChannel, frame.frame);
      v.emission.resize(count);
      v.blackbodyTemperature.resize(count);
      v.blackbodyIntensity = m.emissionScale;
      for (std::size_t n = 0; n < count; ++n) {
        double x = ch[n];
        double kelvin = x > m.emissionThreshold ? m.blackbodyOffset + m.blackbodyScale * x : 0.0;
        v.blackbodyTemperature[n] = float(std::clamp(kelvin, 0.0, 1e6));
        v.emission[n] = glm::vec3(cyclesBlackbodyEmission(kelvin, m.emissionScale));
      }
    }
  }
  if (!v.emission.empty()) {
    bool any = false;
    for (const glm::vec3& e : v.emission) any = any || e.x > 0.0f || e.y > 0.0f || e.z > 0.0f;
    if (!any) {
      v.emission.clear();
      v.blackbodyTemperature.clear();
    }
  }
  buildMacroGrids(v);
  return v;
}

std::vector<std::uint32_t> activeNodes(const PreparedVolume& vol) {
  const glm::ivec3 d = vol.dims;
  std::vector<std::uint8_t> a(std::size_t(vol.nodeCount()), 0), b(a.size(), 0);
  for (std::size_t n = 0; n < a.size(); ++n) a[n] = vol.sigma[n] > 0.0f;
  // Separable dilation by one node along x, y, z.
  const std::size_t stride[3] = {1, std::size_t(d.x), std::size_t(d.x) * d.y};
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < d.z; ++k)
      for (int j = 0; j < d.y; ++j)
        for (int i = 0; i < d.x; ++i) {
          std::size_t n = vol.index(i, j, k);
          int c = axis == 0 ? i : axis == 1 ? j : k;
          int len = d[axis];
          std::uint8_t v = a[n];
          if (c > 0) v |= a[n - stride[axis]];
          if (c + 1 < len) v |= a[n + stride[axis]];
          b[n] = v;
        }
    std::swap(a, b);
  }
  std::vector<std::uint32_t> out;
  for (std::size_t n = 0; n < a.size(); ++n)
    if (a[n]) out.push_back(std::uint32_t(n));
  return out;
}

std::vector<glm::dvec3> fibonacciDirections(int n) {
  std::vector<glm::dvec3> dirs(std::size_t(std::max(n, 0)));
  const double golden = glm::pi<double>() * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    double z = 1.0 - (2.0 * i + 1.0) / n;
    double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    double phi = golden * i;
    dirs[std::size_t(i)] = {r * std::cos(phi), r * std::sin(phi), z};
  }
  return dirs;
}

namespace {

/// Camera optical depth at the nodes from a perspective grid of rays (see cameraOpticalDepth).
/// Returns false (and leaves tau alone) when the volume is not entirely in front of the camera
/// within ±75° of the central direction, where the plane parametrisation degenerates.
/// Nodes whose four rays' transmittances differ by more than this are marched exactly.
constexpr double kRefineTransmittance = 0.02;

bool frustumOpticalDepth(const PreparedVolume& vol, const glm::dvec3& cameraPos, double stepVoxels, double raysPerVoxel,
                         std::vector<float>& tau, const RunContext& ctx) {
  std::atomic<std::int64_t> refined{0};
  const glm::dvec3 camIndex = glm::dvec3(vol.worldToIndex * glm::dvec4(cameraPos, 1.0));
  // Central direction and frame, in world space.
  const glm::dvec3 centre = vol.nodeWorld(vol.dims.x / 2, vol.dims.y / 2, vol.dims.z / 2);
  const glm::dvec3 w = glm::normalize(centre - cameraPos);
  const glm::dvec3 helper = std::abs(w.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 a = glm::normalize(glm::cross(helper, w)), b = glm::cross(w, a);
  double smin = 1e300, smax = -1e300, tmin = 1e300, tmax = -1e300, nearest = 1e300;
  const double maxTan = std::tan(glm::radians(75.0));
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner((c & 1) ? vol.dims.x : -1.0, (c & 2) ? vol.dims.y : -1.0, (c & 4) ? vol.dims.z : -1.0);
    const glm::dvec3 q = glm::dvec3(vol.indexToWorld * glm::dvec4(corner, 1.0)) - cameraPos;
    const double qw = glm::dot(q, w);
    if (!(qw > 0.0)) return false;
    const double s = glm::dot(q, a) / qw, t = glm::dot(q, b) / qw;
    if (std::abs(s) > maxTan || std::abs(t) > maxTan) return false;
    smin = std::min(smin, s);
    smax = std::max(smax, s);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
    nearest = std::min(nearest, glm::length(q));
  }
  // Ray pitch: raysPerVoxel rays per voxel at the distance of the volume's nearest corner, so
  // every node has rays at least that dense around it.
  const double voxel = glm::length(glm::dvec3(vol.indexToWorld * glm::dvec4(1, 0, 0, 0)));
  const double pitch = voxel / (raysPerVoxel * std::max(nearest, voxel));
  const int ns = int(std::ceil((smax - smin) / pitch)) + 2, nt = int(std::ceil((tmax - tmin) / pitch)) + 2;
  if (double(ns) * nt > 64.0 * 1024 * 1024) return false;
  // March every ray once, recording (distance, τ) at step ends (and at the start of each run
  // of steps after a skipped empty region), so τ along the ray is piecewise linear and exact at
  // the recorded points.
  std::vector<std::vector<float>> rays(std::size_t(ns) * nt);
  parallelFor(ctx, 0, std::int64_t(nt), [&](std::int64_t j) {
    for (int i = 0; i < ns; ++i) {
      const double s = smin + (i - 0.5) * pitch, t = tmin + (double(j) - 0.5) * pitch;
      const glm::dvec3 dirWorld = glm::normalize(a * s + b * t + w);
      const glm::dvec3 dirIndex = glm::dvec3(vol.worldToIndex * glm::dvec4(dirWorld, 0.0));
      IndexRay r{camIndex, dirIndex};
      double t0, t1;
      if (!vol.clip(r, 0.0, 1e300, &t0, &t1)) continue;
      std::vector<float>& out = rays[std::size_t(j) * ns + i];
      double tauSum = 0.0, last = -1.0;
      marchSteps(vol, vol.macroSigma, r, t0, t1, PreparedVolume::stepLength(r, stepVoxels),
                 [&](double s0, double s1, const glm::dvec3& p) {
                   if (s0 != last) {
                     out.push_back(float(s0));
                     out.push_back(float(tauSum));
                   }
                   tauSum += double(vol.sampleSigma(p)) * (s1 - s0);
                   out.push_back(float(s1));
                   out.push_back(float(tauSum));
                   last = s1;
                   return true;
                 });
    }
  });
  auto along = [&](int i, int j, double dist) -> double {
    const std::vector<float>& v = rays[std::size_t(j) * ns + i];
    const std::size_t n = v.size() / 2;
    if (n == 0 || dist <= v[0]) return 0.0;
    if (dist >= v[2 * (n - 1)]) return v[2 * (n - 1) + 1];
    std::size_t lo = 0, hi = n - 1;  // v[2lo] ≤ dist < v[2hi]
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (v[2 * mid] <= dist ? lo : hi) = mid;
    }
    const double d0 = v[2 * lo], d1 = v[2 * hi];
    const double f = d1 > d0 ? (dist - d0) / (d1 - d0) : 0.0;
    return v[2 * lo + 1] + f * (v[2 * hi + 1] - v[2 * lo + 1]);
  };
  parallelFor(ctx, 0, std::int64_t(vol.dims.z) * vol.dims.y, [&](std::int64_t row) {
    const int k = int(row / vol.dims.y), j = int(row % vol.dims.y);
    for (int i = 0; i < vol.dims.x; ++i) {
      const glm::dvec3 q = vol.nodeWorld(i, j, k) - cameraPos;
      const double qw = glm::dot(q, w);
      const double fs = (glm::dot(q, a) / qw - smin) / pitch + 0.5, ft = (glm::dot(q, b) / qw - tmin) / pitch + 0.5;
      const int i0 = std::clamp(int(std::floor(fs)), 0, ns - 2), j0 = std::clamp(int(std::floor(ft)), 0, nt - 2);
      const double u = std::clamp(fs - i0, 0.0, 1.0), v = std::clamp(ft - j0, 0.0, 1.0);
      const double dist = glm::length(q);
      const double t00 = along(i0, j0, dist), t10 = along(i0 + 1, j0, dist);
      const double t01 = along(i0, j0 + 1, dist), t11 = along(i0 + 1, j0 + 1, dist);
      const double lo = std::min({t00, t10, t01, t11}), hi = std::max({t00, t10, t01, t11});
      double value = (1 - v) * ((1 - u) * t00 + u * t10) + v * ((1 - u) * t01 + u * t11);
      // Where the surrounding rays see visibly different transmittance (silhouettes of the
      // medium, its support's edges) the blend is not trusted: march this node exactly.
      if (std::exp(-lo) - std::exp(-hi) > kRefineTransmittance) {
        IndexRay r{camIndex, (glm::dvec3(i, j, k) - camIndex) / dist};
        double t0, t1;
        value = vol.clip(r, 0.0, dist, &t0, &t1)
                    ? vol.opticalDepth(r, t0, t1, PreparedVolume::stepLength(r, stepVoxels))
                    : 0.0;
        refined.fetch_add(1, std::memory_order_relaxed);
      }
      tau[vol.index(i, j, k)] = float(value);
    }
  });
  log::debug("camera optical depth: {}×{} rays, {} of {} nodes marched exactly", ns, nt, refined.load(),
             vol.nodeCount());
  return true;
}

}  // namespace

std::vector<float> cameraOpticalDepth(const PreparedVolume& vol, const glm::dvec3& cameraPos, double stepVoxels,
                                      const RunContext& ctx, double raysPerVoxel) {
  std::vector<float> tau(std::size_t(vol.nodeCount()), 0.0f);
  if (vol.maxSigma <= 0.0) return tau;
  if (raysPerVoxel > 0.0 && frustumOpticalDepth(vol, cameraPos, stepVoxels, raysPerVoxel, tau, ctx)) return tau;
  const glm::dvec3 camIndex = glm::dvec3(vol.worldToIndex * glm::dvec4(cameraPos, 1.0));
  parallelFor(ctx, 0, std::int64_t(vol.dims.z) * vol.dims.y, [&](std::int64_t row) {
    int k = int(row / vol.dims.y), j = int(row % vol.dims.y);
    for (int i = 0; i < vol.dims.x; ++i) {
      glm::dvec3 node(i, j, k);
      double dist = glm::length(vol.nodeWorld(i, j, k) - cameraPos);
      if (!(dist > 0.0)) continue;
      IndexRay r{camIndex, (node - camIndex) / dist};
      double t0, t1;
      if (!vol.clip(r, 0.0, dist, &t0, &t1)) continue;
      tau[vol.index(i, j, k)] = float(vol.opticalDepth(r, t0, t1, PreparedVolume::stepLength(r, stepVoxels)));
    }
  });
  return tau;
}

std::vector<float> lightOpticalDepth(const PreparedVolume& vol, const std::vector<std::uint32_t>& active,
                                     const scene::Light& light, double stepVoxels, const RunContext& ctx) {
  std::vector<float> tau(std::size_t(vol.nodeCount()), 0.0f);
  const glm::ivec3 dims = vol.dims;
  const glm::dmat3 lin(vol.worldToIndex);
  const glm::dvec3 lightIndex = glm::dvec3(vol.worldToIndex * glm::dvec4(light.position, 1.0));
  parallelFor(
      ctx, 0, std::int64_t(active.size()),
      [&](std::int64_t a) {
        std::uint32_t n = active[std::size_t(a)];
        int i = int(n % std::uint32_t(dims.x));
        int j = int((n / std::uint32_t(dims.x)) % std::uint32_t(dims.y));
        int k = int(n / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
        glm::dvec3 node(i, j, k);
        IndexRay r;
        double tMax = 1e300;
        if (light.type == scene::LightType::Point) {
          glm::dvec3 toLight = light.position - vol.nodeWorld(i, j, k);
          tMax = glm::length(toLight);
          if (!(tMax > 0.0)) return;
          r = {node, (lightIndex - node) / tMax};
        } else {
          r = {node, lin * (-light.direction)};
        }
        double t0, t1;
        if (!vol.clip(r, 0.0, tMax, &t0, &t1)) return;
        tau[n] = float(vol.opticalDepth(r, t0, t1, PreparedVolume::stepLength(r, stepVoxels)));
      },
      64);
  return tau;
}

std::vector<float> ambientVisibility(const PreparedVolume& vol, const std::vector<std::uint32_t>& active,
                                     int directions, double stepVoxels, const RunContext& ctx,
                                     const Occluder& occluded) {
  std::vector<float> vis(std::size_t(vol.nodeCount()), 0.0f);
  const glm::dmat3 lin(vol.worldToIndex);
  const std::vector<glm::dvec3> world = fibonacciDirections(directions);
  std::vector<IndexRay> dirs;
  for (const glm::dvec3& w : world) dirs.push_back({glm::dvec3(0.0), lin * w});
  const glm::ivec3 dims = vol.dims;
  parallelFor(
      ctx, 0, std::int64_t(active.size()),
      [&](std::int64_t a) {
        std::uint32_t n = active[std::size_t(a)];
        glm::dvec3 node(int(n % std::uint32_t(dims.x)), int((n / std::uint32_t(dims.x)) % std::uint32_t(dims.y)),
                        int(n / (std::uint32_t(dims.x) * std::uint32_t(dims.y))));
        double sum = 0.0;
        const glm::dvec3 x = vol.nodeWorld(int(node.x), int(node.y), int(node.z));
        for (std::size_t w = 0; w < dirs.size(); ++w) {
          if (occluded && occluded(x, world[w], 1e300)) continue;
          const IndexRay& d = dirs[w];
          IndexRay r{node, d.dir};
          double t0, t1;
          if (!vol.clip(r, 0.0, 1e300, &t0, &t1)) {
            sum += 1.0;
            continue;
          }
          sum += std::exp(-vol.opticalDepth(r, t0, t1, PreparedVolume::stepLength(r, stepVoxels), 40.0));
        }
        vis[n] = float(sum / double(dirs.size()));
      },
      16);
  return vis;
}

std::vector<glm::vec3> scatteredEmission(const PreparedVolume& vol, const std::vector<std::uint32_t>& active,
                                         const scene::Medium& medium, const glm::dvec3& cameraPos, int directions,
                                         double stepVoxels, const RunContext& ctx) {
  std::vector<glm::vec3> out;
  if (vol.blackbodyTemperature.empty()) return out;
  out.assign(std::size_t(vol.nodeCount()), glm::vec3(0.0f));
  const glm::ivec3 dims = vol.dims;
  // Index box of the samples that can read a non-zero temperature: one voxel around the
  // emitting nodes (trilinear support).
  glm::dvec3 lo(1e300), hi(-1e300);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i)
        if (vol.blackbodyTemperature[vol.index(i, j, k)] > 0.0f) {
          lo = glm::min(lo, glm::dvec3(i, j, k) - 1.0);
          hi = glm::max(hi, glm::dvec3(i, j, k) + 1.0);
        }
  if (lo.x > hi.x) return out;
  const glm::dmat3 lin(vol.worldToIndex);
  const std::vector<glm::dvec3> world = fibonacciDirections(directions);
  const double weight = 4.0 * glm::pi<double>() / double(world.size());
  parallelFor(
      ctx, 0, std::int64_t(active.size()),
      [&](std::int64_t a) {
        std::uint32_t n = active[std::size_t(a)];
        glm::dvec3 node(int(n % std::uint32_t(dims.x)), int((n / std::uint32_t(dims.x)) % std::uint32_t(dims.y)),
                        int(n / (std::uint32_t(dims.x) * std::uint32_t(dims.y))));
        glm::dvec3 toEye = cameraPos - glm::dvec3(vol.indexToWorld * glm::dvec4(node, 1.0));
        double len = glm::length(toEye);
        toEye = len > 0.0 ? toEye / len : glm::dvec3(0.0, 0.0, 1.0);
        glm::dvec3 sum(0.0);
        for (const glm::dvec3& w : world) {
          IndexRay r{node, lin * w};
          double t0, t1;
          if (!clipIndexBox(r, lo, hi, 0.0, 1e300, &t0, &t1)) continue;
          // Transmittance counts from the node itself, so the march starts at 0.
          const double dt = PreparedVolume::stepLength(r, stepVoxels);
          double tau = 0.0;
          glm::dvec3 gathered(0.0);
          marchSteps(vol, vol.macroActive, r, 0.0, t1, dt, [&](double s0, double s1, const glm::dvec3& p) {
            double sigma = 0.0, kelvin = 0.0;
            forTrilinear(dims, p, [&](std::size_t m, float wt) {
              sigma += wt * vol.sigma[m];
              kelvin += wt * vol.blackbodyTemperature[m];
            });
            const double step = s1 - s0;
            if (kelvin > 0.0) {
              const double perSigma = sigma > 0.0 ? -std::expm1(-sigma * step) / sigma : step;
              gathered += std::exp(-tau) * perSigma * cyclesBlackbodyEmission(kelvin, vol.blackbodyIntensity);
            }
            tau += sigma * step;
            return tau < kOpticalDepthCap;
          });
          sum += weight * phaseTwoLobe(medium, glm::dot(-w, toEye)) * gathered;
        }
        out[n] = glm::vec3(sum);
      },
      16);
  return out;
}

}  // namespace plume::features
