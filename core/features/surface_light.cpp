#include "features/surface_light.h"

#include <cmath>

#include <glm/gtc/constants.hpp>

#include "features/march.h"
#include "features/radiance.h"

namespace plume::features {

namespace {

/// Gather rays stop below this transmittance (what is behind adds < 1e-4 of its radiance).
constexpr double kGatherTermination = 1e-4;

/// An orthonormal frame whose third axis is the unit vector n (Duff et al. 2017).
glm::dmat3 frameAbout(const glm::dvec3& n) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  return glm::dmat3(glm::dvec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
                    glm::dvec3(b, sign + n.y * n.y * a, -n.y), n);
}

}  // namespace

std::vector<glm::dvec3> cosineHemisphere(int n) {
  std::vector<glm::dvec3> out;
  out.reserve(std::size_t(std::max(n, 1)));
  const double golden = glm::pi<double>() * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < std::max(n, 1); ++i) {
    const double r = std::sqrt((i + 0.5) / std::max(n, 1));
    const double phi = golden * i;
    out.emplace_back(r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - r * r)));
  }
  return out;
}

SurfaceGather::SurfaceGather(const PreparedVolume& vol, const MediumLight& light, const scene::Medium& medium,
                             const scene::Bvh& bvh, double rayOffset, glm::dvec3 ambient, int directions,
                             double stepVoxels, SurfaceRadiance bounce)
    : vol_(vol),
      light_(light),
      medium_(medium),
      bvh_(bvh),
      offset_(rayOffset),
      ambient_(ambient),
      stepVoxels_(stepVoxels),
      bounce_(std::move(bounce)),
      local_(cosineHemisphere(directions)) {}

glm::dvec3 SurfaceGather::incoming(const glm::dvec3& x, const glm::dvec3& normal, const glm::dvec3& geometric) const {
  const glm::dmat3 frame = frameAbout(normal);
  const glm::dvec3 origin = x + geometric * offset_;
  glm::dvec3 sum(0.0);
  for (const glm::dvec3& l : local_) {
    const glm::dvec3 dir = frame * l;
    if (glm::dot(dir, geometric) <= 0.0) continue;  // below the face (smooth normals): the face's own shadow
    const scene::Ray ray{origin, dir};
    const std::optional<scene::RayHit> hit = bvh_.empty() ? std::nullopt : bvh_.intersect(ray, offset_, 1e300);
    double T = 1.0;
    glm::dvec3 L = vol_.empty() ? glm::dvec3(0.0) : marchMedium(origin, dir, hit ? hit->t : 1e300, x, &T);
    if (T > 0.0) L += T * (hit ? (bounce_ ? bounce_(*hit, ray) : glm::dvec3(0.0)) : ambient_);
    sum += L;
  }
  return sum / double(local_.size());
}

glm::dvec3 SurfaceGather::marchMedium(const glm::dvec3& origin, const glm::dvec3& dir, double tEnd,
                                      const glm::dvec3& x, double* transmittance) const {
  const IndexRay r = vol_.toIndex(origin, dir);
  double ta, tb;
  *transmittance = 1.0;
  if (!vol_.clip(r, 0.0, tEnd, &ta, &tb)) return glm::dvec3(0.0);
  // Phase toward the surface (−dir) of each light's propagation.
  std::vector<double> phase(light_.directed.size());
  for (std::size_t l = 0; l < phase.size(); ++l) {
    const MediumLight::Directed& d = light_.directed[l];
    glm::dvec3 p = d.point ? x - d.position : d.propagation;
    const double len = glm::length(p);
    p = len > 0.0 ? p / len : glm::dvec3(0.0, 0.0, -1.0);
    phase[l] = phaseTwoLobe(medium_, glm::dot(p, -dir));
  }
  const bool iso = !light_.isotropic.empty();
  const bool planck = !vol_.emission.empty();
  const bool blackbody = !vol_.blackbodyTemperature.empty();
  const double dt = PreparedVolume::stepLength(r, stepVoxels_);
  glm::dvec3 L(0.0);
  double tau = 0.0, T = 1.0;
  marchSteps(vol_, vol_.macroActive, r, ta, tb, dt, [&](double s0, double s1, const glm::dvec3& p) {
    double sigma = 0.0, kelvin = 0.0;
    glm::dvec3 scattered(0.0), emission(0.0);  // Σ w σ_n a_n S_n, Σ w ε_n
    forTrilinear(vol_.dims, p, [&](std::size_t n, float w) {
      const double ws = double(w) * vol_.sigma[n];
      sigma += ws;
      if (ws > 0.0) {
        glm::dvec3 s(0.0);
        for (std::size_t l = 0; l < phase.size(); ++l) s += phase[l] * glm::dvec3(light_.directed[l].reaching[n]);
        if (iso) s += glm::dvec3(light_.isotropic[n]);
        scattered += ws * s;
      }
      if (planck) emission += double(w) * glm::dvec3(vol_.emission[n]);
      if (blackbody) kelvin += double(w) * vol_.blackbodyTemperature[n];
    });
    if (blackbody && kelvin > 0.0) emission = cyclesBlackbodyEmission(kelvin, vol_.blackbodyIntensity);
    const double len = s1 - s0;
    const double dtau = sigma * len;
    const double absorbed = -std::expm1(-dtau);
    if (sigma > 0.0) L += T * absorbed * (scattered / sigma + emission / sigma);
    else L += T * len * emission;
    tau += dtau;
    T = std::exp(-tau);
    return T >= kGatherTermination;
  });
  *transmittance = T >= kGatherTermination ? T : 0.0;
  return L;
}

}  // namespace plume::features
