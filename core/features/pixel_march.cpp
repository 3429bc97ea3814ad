#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <glm/gtc/constants.hpp>

#include "features/frame_stages.h"
#include "features/march.h"
#include "features/radiance.h"
#include "util/error.h"
#include "util/parallel.h"

// Stage 4 of the feature engine (frame_stages.h): the pixel rays, 𝓘 of eq. (8), and the
// per-pixel channels.

namespace plume::features::detail {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// σ_ε of eq. (16): the extinction of air, bounding the mean free path by 2000.
constexpr double kSigmaEpsilon = 1.0 / 2000.0;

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

/// The pixel channels of a frame while its rays are traced: only those of the plan's passes
/// are allocated and written.
struct PixelChannels {
  PixelChannels(const FeaturePlan& plan, bool hasTemperature, int lineComponents, std::size_t pixels)
      : light(plan.light), meanFreePath(plan.meanFreePath), temperature(plan.temperature && hasTemperature),
        objectId(plan.objectId) {
    auto sized = [pixels](bool on) { return std::vector<float>(on ? pixels : 0); };
    ir = sized(light), ig = sized(light), ib = sized(light);
    labL = sized(light), labA = sized(light), labB = sized(light), tone = sized(light);
    tr = sized(true), mask = sized(true);
    mfp = sized(meanFreePath), temp = sized(temperature), oid = sized(objectId);
    hitAt.assign(pixels, 0);
    line.assign(std::size_t(lineComponents), std::vector<float>(pixels));
  }
  bool light, meanFreePath, temperature, objectId;
  std::vector<float> ir, ig, ib, labL, labA, labB, tone, tr, mask, mfp, temp, oid;
  std::vector<std::uint8_t> hitAt;  ///< a ray of the pixel hit a surface
  std::vector<std::vector<float>> line;
};

/// One pixel ray through the medium and onto the first surface.
class RayTracer {
 public:
  explicit RayTracer(const FrameWork& w) : w_(w), lineComponents_(w.line.components()) {}

  RaySample trace(double px, double py) const {
    RaySample rs;
    const scene::Ray ray = w_.cam.ray(px, py);
    double tEnd = 1e300;
    std::optional<scene::RayHit> hit;
    if (w_.surfaces) {
      hit = w_.surfaces->bvh.intersect(ray, 1e-9, 1e300);
      if (hit) tEnd = hit->t;
    }
    double T = 1.0;
    bool terminated = false;
    if (!w_.vol->empty()) terminated = !marchMedium(ray, tEnd, rs, T);
    rs.transmittance = T;
    if (hit && !terminated) {
      shadeHit(ray, *hit, T, rs);
    } else if (hit) {
      rs.surfaceHit = true;
      rs.transmittance = 0.0;
    } else {
      rs.temperature += T * w_.settings.backgroundTemperature;
    }
    return rs;
  }

 private:
  /// Accumulates the medium in front of tEnd into rs and T; false when the ray terminated.
  bool marchMedium(const scene::Ray& ray, double tEnd, RaySample& rs, double& T) const {
    const PreparedVolume& vol = *w_.vol;
    const IndexRay r = vol.toIndex(ray.origin, ray.dir);
    double ta, tb;
    if (!vol.clip(r, 0.0, tEnd, &ta, &tb)) return true;
    const double dt = PreparedVolume::stepLength(r, w_.settings.stepVoxels);
    const glm::ivec3 dims = vol.dims;
    const double minLen = dt * 1e-12;
    const double term = w_.settings.terminationTransmittance;
    const bool cycles = w_.plan.light && !vol.blackbodyTemperature.empty();
    const bool albedoGrid = !vol.albedo.empty();
    const std::vector<NodeSource>& src = w_.src;
    const int lineComponents = lineComponents_;
    double tau = 0.0;
    bool terminated = false;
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
        if (albedoGrid) scatter += (w * ns.sigma) * vol.albedo[n];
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
        v.emission = glm::vec3(cyclesBlackbodyEmission(v.blackbody, vol.blackbodyIntensity));
      const double dtau = s * len;
      const double absorbed = -std::expm1(-dtau);            // 1 − exp(−σΔ)
      const double perSigma = s > 0.0 ? absorbed / s : len;  // (1 − exp(−σΔ)) / σ
      rs.rgb += T * (absorbed * glm::dvec3(v.radiance) + perSigma * glm::dvec3(v.emission));
      rs.meanFreePath += T * absorbed / (s + kSigmaEpsilon);
      rs.temperature += T * absorbed * double(v.temperature);
      LineValues phi{};
      const bool lineSample = lineComponents > 0 && s > 0.0;
      if (lineSample) {
        w_.line.sample(p, phi.data());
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
    marchSteps(vol, vol.macroActive, r, ta, tb, dt, [&](double s0, double s1, const glm::dvec3&) {
      double sig0 = s0 == prevEnd ? prevSigma : double(vol.sampleSigma(r.origin + s0 * r.dir));
      double sig1 = double(vol.sampleSigma(r.origin + s1 * r.dir));
      prevEnd = s1;
      prevSigma = sig1;
      return piece(piece, s0, s1, sig0, sig1, 0);
    });
    return !terminated;
  }

  /// The surface behind the medium (weight T): its shading, temperature, line terms and id.
  void shadeHit(const scene::Ray& ray, const scene::RayHit& hit, double T, RaySample& rs) const {
    const SurfaceSet& set = *w_.surfaces;
    rs.surfaceHit = true;
    const scene::Surface& surf = w_.scene.surfaces[std::size_t(set.triangleSurface[hit.triangle])];
    const glm::dvec3 x = ray.origin + hit.t * ray.dir;
    const glm::dvec3 n = set.mesh.shadingNormal(hit.triangle, hit.barycentric, hit.normal);
    if (w_.gather)
      rs.rgb += T * shadeSurface(surf, x, n, hit.normal, w_.lights, w_.gather->incoming(x, n, hit.normal), *w_.vol,
                                 set, w_.settings.nodeStepVoxels);
    rs.temperature += T * w_.settings.surfaceTemperature;
    if (lineComponents_ > 0) {
      SurfacePoint sp{x, n, set.mesh.triangles[hit.triangle], hit.barycentric};
      const glm::dvec2 k = set.curvature.at(hit.triangle, hit.barycentric);
      // The estimate's mean curvature is signed for the winding normal; seen from the back
      // side the surface bends the other way.
      const bool front = glm::dot(set.mesh.faceNormal(hit.triangle), hit.normal) >= 0.0;
      sp.gaussianCurvature = k.x;
      sp.meanCurvature = front ? k.y : -k.y;
      LineValues phi{};
      w_.line.surface(sp, phi.data());
      for (int c = 0; c < lineComponents_; ++c) rs.line[std::size_t(c)] += T * phi[std::size_t(c)];
    }
    if (T > 0.5) rs.objectId = surf.objectId;
    rs.transmittance = 0.0;
  }

  const FrameWork& w_;
  const int lineComponents_;
};

float finite(double v) {
  return float(std::clamp(v, -double(std::numeric_limits<float>::max()), double(std::numeric_limits<float>::max())));
}

/// One pixel from the rays at `offs`, written into the channels.
void shadePixel(const RayTracer& tracer, const FeatureSettings& settings, int W, int x, int y,
                const std::vector<glm::dvec2>& offs, PixelChannels& ch) {
  const int spp = int(offs.size());
  const int lineComponents = int(ch.line.size());
  glm::dvec3 rgb(0.0);
  double m = 0.0, c = 0.0, T = 0.0;
  bool anyHit = false;
  int id = 0;
  LineValues lineSum{};
  for (int s = 0; s < spp; ++s) {
    RaySample rs = tracer.trace(x + offs[std::size_t(s)].x, double(y) + offs[std::size_t(s)].y);
    rgb += rs.rgb;
    m += rs.meanFreePath;
    c += rs.temperature;
    T += rs.transmittance;
    anyHit = anyHit || rs.surfaceHit;
    if (s == 0) id = rs.objectId;
    for (int k = 0; k < lineComponents; ++k) lineSum[std::size_t(k)] += rs.line[std::size_t(k)];
  }
  const double inv = 1.0 / spp;
  rgb *= inv;
  T *= inv;
  const std::size_t p = std::size_t(y) * W + x;
  ch.tr[p] = float(T);
  ch.mask[p] = (1.0 - T > settings.maskThreshold || anyHit) ? 1.0f : 0.0f;
  ch.hitAt[p] = anyHit ? 1 : 0;
  if (ch.meanFreePath) ch.mfp[p] = float(std::clamp(m * inv, 0.0, 1.0 / kSigmaEpsilon));
  if (ch.temperature) ch.temp[p] = finite(c * inv);
  if (ch.objectId) ch.oid[p] = float(id);
  if (ch.light) {
    ch.ir[p] = finite(rgb.r);
    ch.ig[p] = finite(rgb.g);
    ch.ib[p] = finite(rgb.b);
    const glm::dvec3 lab = linearRgbToLab(glm::dvec3(ch.ir[p], ch.ig[p], ch.ib[p]));
    ch.labL[p] = finite(lab.x);
    ch.labA[p] = finite(lab.y);
    ch.labB[p] = finite(lab.z);
    ch.tone[p] = float(toneMapLightness(lab.x));
  }
  for (int k = 0; k < lineComponents; ++k) ch.line[std::size_t(k)][p] = finite(lineSum[std::size_t(k)] * inv);
}

/// The finished pixel channels into the frame, by name.
void storeChannels(FrameWork& w, PixelChannels& ch) {
  auto& out = w.out.channels;
  if (ch.light) {
    out["intensity_r"] = std::move(ch.ir);
    out["intensity_g"] = std::move(ch.ig);
    out["intensity_b"] = std::move(ch.ib);
    out["intensity_l"] = std::move(ch.labL);
    out["intensity_astar"] = std::move(ch.labA);
    out["intensity_bstar"] = std::move(ch.labB);
    out["intensity_l_tonemapped"] = std::move(ch.tone);
  }
  out["transmittance"] = std::move(ch.tr);
  if (ch.meanFreePath) out["mean_free_path"] = std::move(ch.mfp);
  if (ch.temperature) out["temperature"] = std::move(ch.temp);
  out["mask"] = std::move(ch.mask);
  if (ch.objectId) out["object_id"] = std::move(ch.oid);
  if (w.normalAt >= 0) {
    out["apparent_normal_x"] = std::move(ch.line[std::size_t(w.normalAt)]);
    out["apparent_normal_y"] = std::move(ch.line[std::size_t(w.normalAt + 1)]);
    out["apparent_normal_z"] = std::move(ch.line[std::size_t(w.normalAt + 2)]);
  }
  if (w.curvatureAt >= 0) {
    out["gaussian_curvature"] = std::move(ch.line[std::size_t(w.curvatureAt)]);
    out["mean_curvature"] = std::move(ch.line[std::size_t(w.curvatureAt + 1)]);
  }
  if (w.velocityAt >= 0) {
    std::vector<float> u = std::move(ch.line[std::size_t(w.velocityAt)]);
    std::vector<float> v = std::move(ch.line[std::size_t(w.velocityAt + 1)]);
    std::vector<float> norm(u.size());
    for (std::size_t p = 0; p < u.size(); ++p)
      norm[p] = float(std::min(std::hypot(double(u[p]), double(v[p])), double(std::numeric_limits<float>::max())));
    out["apparent_relative_velocity_u"] = std::move(u);
    out["apparent_relative_velocity_v"] = std::move(v);
    out["apparent_relative_velocity_norm"] = std::move(norm);
  }
}

}  // namespace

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

double traceTransmittance(const FrameWork& w, double px, double py) {
  // The same σ pieces, refinement and termination as the pixel rays, so the silhouette context's
  // margin continues the frame's transmittance channel.
  const scene::Ray ray = w.cam.ray(px, py);
  if (w.surfaces && w.surfaces->bvh.occluded(ray, 1e-9, 1e300)) return 0.0;  // a hit counts 0
  const PreparedVolume& vol = *w.vol;
  if (vol.empty()) return 1.0;
  const IndexRay r = vol.toIndex(ray.origin, ray.dir);
  double ta, tb;
  if (!vol.clip(r, 0.0, 1e300, &ta, &tb)) return 1.0;
  const double dt = PreparedVolume::stepLength(r, w.settings.stepVoxels);
  const double minLen = dt * 1e-12;
  const double term = w.settings.terminationTransmittance;
  double tau = 0.0;
  bool terminated = false;
  auto piece = [&](auto&& self, double s0, double s1, double sig0, double sig1, int depth) -> bool {
    const double len = s1 - s0;
    const double mid = 0.5 * (s0 + s1);
    const double sm = double(vol.sampleSigma(r.origin + mid * r.dir));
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
  marchSteps(vol, vol.macroActive, r, ta, tb, dt, [&](double s0, double s1, const glm::dvec3&) {
    const double sig0 = s0 == prevEnd ? prevSigma : double(vol.sampleSigma(r.origin + s0 * r.dir));
    const double sig1 = double(vol.sampleSigma(r.origin + s1 * r.dir));
    prevEnd = s1;
    prevSigma = sig1;
    return piece(piece, s0, s1, sig0, sig1, 0);
  });
  return terminated ? 0.0 : std::exp(-tau);
}

void marchPixels(FrameWork& w) {
  w.ctx.report(0.6, "line-of-sight integration");
  const auto t = Clock::now();
  const int W = w.cam.width, H = w.cam.height;
  w.out.width = W;
  w.out.height = H;
  PixelChannels ch(w.plan, w.vol->hasTemperature, w.line.components(), std::size_t(W) * H);
  const RayTracer tracer(w);
  const int spp = w.settings.supersamples;
  const std::vector<glm::dvec2> offsets = pixelOffsets(spp, w.settings.filterWidth);
  parallelFor(w.ctx, 0, H, [&](std::int64_t y) {
    for (int x = 0; x < W; ++x) shadePixel(tracer, w.settings, W, x, int(y), offsets, ch);
  });
  // Adaptive: pixels whose footprint holds an edge — the surface hit or the intensity changes to
  // a neighbour — traced again with more rays over the filter (the plan computes the intensity).
  if (w.settings.adaptiveSamples > spp) {
    if (!ch.light) throw InternalError("adaptive sampling without the light pass");
    const std::vector<std::uint32_t> edges = edgePixels(ch.ig, ch.hitAt, W, H, kEdgeContrast);
    const std::vector<glm::dvec2> dense = pixelOffsets(w.settings.adaptiveSamples, w.settings.filterWidth);
    parallelFor(w.ctx, 0, std::int64_t(edges.size()), [&](std::int64_t i) {
      const std::uint32_t p = edges[std::size_t(i)];
      shadePixel(tracer, w.settings, W, int(p % std::uint32_t(W)), int(p / std::uint32_t(W)), dense, ch);
    }, 16);
    w.out.adaptivePixels = edges.size();
  }
  w.out.timings.march = secondsSince(t);
  storeChannels(w, ch);
}

}  // namespace plume::features::detail
