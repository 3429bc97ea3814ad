#pragma once
/// Inner loops shared by the feature marches: ray–box clipping in index space, trilinear
/// corner weights with zero outside the lattice, and the midpoint-rule step loop with
/// empty-space skipping over the macro grid (exact: skipped samples would read σ = 0).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "features/volume_fields.h"

namespace plume::features {

/// Slab test of p(t) = o + t·d against [lo, hi]; intersects with [tMin, tMax].
inline bool clipIndexBox(const IndexRay& r, const glm::dvec3& lo, const glm::dvec3& hi, double tMin, double tMax,
                         double* t0, double* t1) {
  double a = tMin, b = tMax;
  for (int c = 0; c < 3; ++c) {
    double o = r.origin[c], d = r.dir[c];
    if (d == 0.0) {
      if (o < lo[c] || o > hi[c]) return false;
      continue;
    }
    double inv = 1.0 / d;
    double n = (lo[c] - o) * inv, f = (hi[c] - o) * inv;
    if (n > f) std::swap(n, f);
    a = std::max(a, n);
    b = std::min(b, f);
  }
  *t0 = a;
  *t1 = b;
  return b > a;
}

/// Calls f(linearIndex, weight) for the trilinear corners of index-space point p that lie in
/// the lattice (zero padding outside).
template <typename F>
inline void forTrilinear(const glm::ivec3& dims, const glm::dvec3& p, F&& f) {
  double fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  int i0 = int(fx), j0 = int(fy), k0 = int(fz);
  float wx = float(p.x - fx), wy = float(p.y - fy), wz = float(p.z - fz);
  const std::size_t sx = 1, sy = std::size_t(dims.x), sz = std::size_t(dims.x) * dims.y;
  if (i0 >= 0 && j0 >= 0 && k0 >= 0 && i0 + 1 < dims.x && j0 + 1 < dims.y && k0 + 1 < dims.z) {
    std::size_t b = std::size_t(k0) * sz + std::size_t(j0) * sy + std::size_t(i0);
    float ux = 1.0f - wx, uy = 1.0f - wy, uz = 1.0f - wz;
    f(b, ux * uy * uz);
    f(b + sx, wx * uy * uz);
    f(b + sy, ux * wy * uz);
    f(b + sx + sy, wx * wy * uz);
    f(b + sz, ux * uy * wz);
    f(b + sx + sz, wx * uy * wz);
    f(b + sy + sz, ux * wy * wz);
    f(b + sx + sy + sz, wx * wy * wz);
    return;
  }
  for (int c = 0; c < 8; ++c) {
    int i = i0 + (c & 1), j = j0 + ((c >> 1) & 1), k = k0 + ((c >> 2) & 1);
    if (i < 0 || j < 0 || k < 0 || i >= dims.x || j >= dims.y || k >= dims.z) continue;
    float w = ((c & 1) ? wx : 1.0f - wx) * (((c >> 1) & 1) ? wy : 1.0f - wy) * (((c >> 2) & 1) ? wz : 1.0f - wz);
    f(std::size_t(k) * sz + std::size_t(j) * sy + std::size_t(i), w);
  }
}

/// Midpoint-rule march over [ta, tb] with steps of `dt` (the last one shorter): calls
/// sample(s0, s1, p) with the step's parameter range and its index-space midpoint p until it
/// returns false. Steps whose macro cell has `macro` value 0 are skipped to the cell's exit.
template <typename Sample>
inline void marchSteps(const PreparedVolume& vol, const std::vector<float>& macro, const IndexRay& r, double ta,
                       double tb, double dt, Sample&& sample) {
  if (!(tb > ta) || !(dt > 0.0)) return;
  const double span = tb - ta;
  const std::int64_t steps = std::int64_t(std::ceil(span / dt));
  const glm::ivec3 md = vol.macroDims;
  const double b = double(kMacroBlock);
  for (std::int64_t k = 0; k < steps;) {
    double s0 = ta + double(k) * dt;
    double s1 = std::min(tb, s0 + dt);
    glm::dvec3 p = r.origin + (0.5 * (s0 + s1)) * r.dir;
    glm::ivec3 m = glm::clamp(glm::ivec3(glm::floor((p + 1.0) / b)), glm::ivec3(0), md - 1);
    if (macro[(std::size_t(m.z) * md.y + m.y) * md.x + m.x] == 0.0f) {
      // Exit of the macro cell [m·b − 1, (m+1)·b − 1] along the ray.
      double exitT = 1e300;
      for (int c = 0; c < 3; ++c) {
        double d = r.dir[c];
        if (d == 0.0) continue;
        double bound = d > 0.0 ? (m[c] + 1) * b - 1.0 : m[c] * b - 1.0;
        exitT = std::min(exitT, (bound - r.origin[c]) / d);
      }
      std::int64_t next = exitT >= tb ? steps : std::int64_t(std::floor((exitT - ta) / dt));
      k = std::max(k + 1, next);
      continue;
    }
    if (!sample(s0, s1, p)) return;
    ++k;
  }
}

}  // namespace plume::features
