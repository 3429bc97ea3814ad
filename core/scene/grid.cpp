/// DenseGrid: construction, transforms, trilinear and cubic B-spline sampling, value range.
///
/// Index space: the centre of cell (i,j,k) is the point (i,j,k); a cell spans index ±0.5.
/// The cubic sampler is the uniform cubic B-spline (approximating, C2) over cell centres; its
/// derivatives are with respect to index-space coordinates. Arithmetic is in double precision.
#include "scene/grid.h"

#include <cmath>
#include <limits>

#include "util/error.h"

namespace plume::scene {

namespace {

/// Cubic B-spline weights, first and second derivatives for the four taps at offsets -1, 0, 1,
/// 2 from floor(x), with t = x - floor(x) in [0, 1).
struct Bspline1d {
  int base = 0;
  double w[4];
  double d[4];
  double s[4];
};

Bspline1d bspline1d(double x) {
  Bspline1d b;
  const double f = std::floor(x);
  const double t = x - f;
  const double u = 1.0 - t;
  const double t2 = t * t;
  const double t3 = t2 * t;
  b.base = int(f) - 1;
  b.w[0] = u * u * u / 6.0;
  b.w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  b.w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  b.w[3] = t3 / 6.0;
  b.d[0] = -0.5 * u * u;
  b.d[1] = 1.5 * t2 - 2.0 * t;
  b.d[2] = -1.5 * t2 + t + 0.5;
  b.d[3] = 0.5 * t2;
  b.s[0] = u;
  b.s[1] = 3.0 * t - 2.0;
  b.s[2] = 1.0 - 3.0 * t;
  b.s[3] = t;
  return b;
}

/// True when index-space position p is so far outside the array that every tap of a kernel
/// with the given reach (cells from the sample point) lies outside.
bool beyondReach(const glm::dvec3& p, const glm::ivec3& dims, double reach) {
  return !(p.x > -reach && p.y > -reach && p.z > -reach && p.x < dims.x - 1 + reach && p.y < dims.y - 1 + reach &&
           p.z < dims.z - 1 + reach);
}

}  // namespace

DenseGrid::DenseGrid(glm::ivec3 dims, const glm::dmat4& indexToWorld, float background)
    : dims_(dims), background_(background) {
  if (dims.x < 0 || dims.y < 0 || dims.z < 0)
    throw InternalError(fmt::format("DenseGrid: negative dimensions {}x{}x{}", dims.x, dims.y, dims.z));
  setIndexToWorld(indexToWorld);
  data_.assign(std::size_t(voxelCount()), background);
}

void DenseGrid::setIndexToWorld(const glm::dmat4& m) {
  indexToWorld_ = m;
  worldToIndex_ = glm::inverse(m);
}

glm::dvec3 DenseGrid::voxelSize() const {
  return {glm::length(glm::dvec3(indexToWorld_[0])), glm::length(glm::dvec3(indexToWorld_[1])),
          glm::length(glm::dvec3(indexToWorld_[2]))};
}

Box3 DenseGrid::worldBounds() const {
  Box3 box;
  if (empty()) return box;
  const glm::dvec3 lo(-0.5);
  const glm::dvec3 hi = glm::dvec3(dims_) - 0.5;
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
    box.extend(glm::dvec3(indexToWorld_ * glm::dvec4(p, 1.0)));
  }
  return box;
}

float DenseGrid::sampleTrilinear(const glm::dvec3& p) const {
  if (empty() || beyondReach(p, dims_, 1.0)) return background_;
  const glm::dvec3 f = glm::floor(p);
  const glm::dvec3 t = p - f;
  const int i = int(f.x), j = int(f.y), k = int(f.z);
  const bool inside = i >= 0 && j >= 0 && k >= 0 && i + 1 < dims_.x && j + 1 < dims_.y && k + 1 < dims_.z;
  double c[2][2][2];
  if (inside) {
    for (int dk = 0; dk < 2; ++dk)
      for (int dj = 0; dj < 2; ++dj) {
        const float* row = &data_[linearIndex(i, j + dj, k + dk)];
        c[dk][dj][0] = row[0];
        c[dk][dj][1] = row[1];
      }
  } else {
    for (int dk = 0; dk < 2; ++dk)
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) c[dk][dj][di] = value(i + di, j + dj, k + dk);
  }
  double v = 0.0;
  for (int dk = 0; dk < 2; ++dk) {
    const double wk = dk ? t.z : 1.0 - t.z;
    for (int dj = 0; dj < 2; ++dj) {
      const double wj = dj ? t.y : 1.0 - t.y;
      v += wk * wj * (c[dk][dj][0] * (1.0 - t.x) + c[dk][dj][1] * t.x);
    }
  }
  return float(v);
}

void DenseGrid::evalCubic(const glm::dvec3& p, float* value, glm::dvec3* gradient, glm::dmat3* hessian) const {
  if (empty() || beyondReach(p, dims_, 2.0)) {
    if (value) *value = background_;
    if (gradient) *gradient = glm::dvec3(0.0);
    if (hessian) *hessian = glm::dmat3(0.0);
    return;
  }
  const Bspline1d bx = bspline1d(p.x), by = bspline1d(p.y), bz = bspline1d(p.z);
  const bool inside = bx.base >= 0 && by.base >= 0 && bz.base >= 0 && bx.base + 3 < dims_.x && by.base + 3 < dims_.y &&
                      bz.base + 3 < dims_.z;
  const bool wantGrad = gradient != nullptr;
  const bool wantHess = hessian != nullptr;
  double v = 0.0;
  double g[3] = {0.0, 0.0, 0.0};
  double h[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // xx yy zz xy xz yz
  for (int c = 0; c < 4; ++c) {
    const int k = bz.base + c;
    for (int b = 0; b < 4; ++b) {
      const int j = by.base + b;
      double row[4];
      if (inside) {
        const float* src = &data_[linearIndex(bx.base, j, k)];
        for (int a = 0; a < 4; ++a) row[a] = src[a];
      } else {
        for (int a = 0; a < 4; ++a) row[a] = this->value(bx.base + a, j, k);
      }
      // Contract along x first: value, d/dx and d²/dx² of this row.
      double r0 = 0.0, r1 = 0.0, r2 = 0.0;
      for (int a = 0; a < 4; ++a) {
        r0 += bx.w[a] * row[a];
        r1 += bx.d[a] * row[a];
        r2 += bx.s[a] * row[a];
      }
      const double wyz = by.w[b] * bz.w[c];
      v += wyz * r0;
      if (wantGrad || wantHess) {
        const double dyz = by.d[b] * bz.w[c];
        const double ydz = by.w[b] * bz.d[c];
        if (wantGrad) {
          g[0] += wyz * r1;
          g[1] += dyz * r0;
          g[2] += ydz * r0;
        }
        if (wantHess) {
          h[0] += wyz * r2;
          h[1] += by.s[b] * bz.w[c] * r0;
          h[2] += by.w[b] * bz.s[c] * r0;
          h[3] += dyz * r1;
          h[4] += ydz * r1;
          h[5] += by.d[b] * bz.d[c] * r0;
        }
      }
    }
  }
  if (value) *value = float(v);
  if (gradient) *gradient = glm::dvec3(g[0], g[1], g[2]);
  if (hessian) {
    glm::dmat3& m = *hessian;
    m[0][0] = h[0];
    m[1][1] = h[1];
    m[2][2] = h[2];
    m[0][1] = m[1][0] = h[3];
    m[0][2] = m[2][0] = h[4];
    m[1][2] = m[2][1] = h[5];
  }
}

float DenseGrid::sampleCubic(const glm::dvec3& p) const {
  float v = 0.0f;
  evalCubic(p, &v, nullptr, nullptr);
  return v;
}

glm::dvec3 DenseGrid::gradientCubic(const glm::dvec3& p) const {
  glm::dvec3 g(0.0);
  evalCubic(p, nullptr, &g, nullptr);
  return g;
}

glm::dmat3 DenseGrid::hessianCubic(const glm::dvec3& p) const {
  glm::dmat3 h(0.0);
  evalCubic(p, nullptr, nullptr, &h);
  return h;
}

ValueRange DenseGrid::range() const {
  ValueRange r;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (float v : data_) {
    if (!std::isfinite(v)) {
      ++r.nonFinite;
      continue;
    }
    lo = std::min(lo, double(v));
    hi = std::max(hi, double(v));
  }
  if (lo <= hi) {
    r.min = lo;
    r.max = hi;
  }
  return r;
}

}  // namespace plume::scene
