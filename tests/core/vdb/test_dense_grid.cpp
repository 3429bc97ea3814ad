/// DenseGrid truths: trilinear and cubic B-spline reproduce linear fields, the B-spline Hessian
/// of x² is 2, background outside, transforms and bounds, value range.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/grid.h"

using plume::scene::DenseGrid;

namespace {

DenseGrid makeField(glm::ivec3 dims, double (*f)(double, double, double), float background = 0.0f) {
  DenseGrid g(dims, glm::dmat4(1.0), background);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) g.at(i, j, k) = float(f(i, j, k));
  return g;
}

double linearField(double x, double y, double z) {
  return 0.5 + 0.25 * x - 0.125 * y + 0.375 * z;
}
double squareField(double x, double, double) {
  return x * x;
}
double mixedField(double x, double y, double z) {
  return x * y + 0.5 * z * z;
}

}  // namespace

TEST_CASE("dense grid: construction fills background and reports dims") {
  DenseGrid g({3, 4, 5}, glm::dmat4(1.0), 2.5f);
  CHECK(g.dims() == glm::ivec3(3, 4, 5));
  CHECK(g.voxelCount() == 60);
  CHECK(g.at(2, 3, 4) == 2.5f);
  CHECK(g.linearIndex(1, 2, 3) == std::size_t((3 * 4 + 2) * 3 + 1));
  CHECK(DenseGrid().empty());
}

TEST_CASE("dense grid: trilinear reproduces a linear field exactly") {
  DenseGrid g = makeField({6, 5, 7}, linearField);
  for (glm::dvec3 p : {glm::dvec3(0.0), glm::dvec3(1.3, 2.7, 3.1), glm::dvec3(4.99, 3.5, 5.25),
                       glm::dvec3(2.0, 1.0, 6.0), glm::dvec3(0.01, 3.99, 0.5)}) {
    CHECK(g.sampleTrilinear(p) == doctest::Approx(linearField(p.x, p.y, p.z)).epsilon(1e-6));
  }
}

TEST_CASE("dense grid: cubic B-spline reproduces linear fields (value and gradient)") {
  DenseGrid g = makeField({8, 8, 8}, linearField);
  for (glm::dvec3 p :
       {glm::dvec3(3.0), glm::dvec3(2.3, 4.7, 3.1), glm::dvec3(1.5, 5.25, 4.75), glm::dvec3(4.999, 1.001, 2.5)}) {
    float v = 0.0f;
    glm::dvec3 grad;
    glm::dmat3 hess;
    g.evalCubic(p, &v, &grad, &hess);
    CHECK(v == doctest::Approx(linearField(p.x, p.y, p.z)).epsilon(1e-6));
    CHECK(grad.x == doctest::Approx(0.25).epsilon(1e-9));
    CHECK(grad.y == doctest::Approx(-0.125).epsilon(1e-9));
    CHECK(grad.z == doctest::Approx(0.375).epsilon(1e-9));
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) CHECK(std::abs(hess[a][b]) < 1e-9);
    CHECK(g.sampleCubic(p) == v);
    CHECK(g.gradientCubic(p) == grad);
  }
}

TEST_CASE("dense grid: cubic B-spline Hessian of x^2 is exactly 2") {
  DenseGrid g = makeField({10, 6, 6}, squareField);
  for (glm::dvec3 p : {glm::dvec3(4.0, 2.5, 2.5), glm::dvec3(3.3, 2.1, 2.9), glm::dvec3(5.75, 2.0, 3.0)}) {
    glm::dmat3 h = g.hessianCubic(p);
    CHECK(h[0][0] == doctest::Approx(2.0).epsilon(1e-9));
    CHECK(std::abs(h[1][1]) < 1e-9);
    CHECK(std::abs(h[2][2]) < 1e-9);
    CHECK(std::abs(h[0][1]) < 1e-9);
    CHECK(std::abs(h[0][2]) < 1e-9);
    CHECK(std::abs(h[1][2]) < 1e-9);
    // Quadratics come back up to a constant offset (1/3 for x²), the gradient exactly.
    CHECK(g.gradientCubic(p).x == doctest::Approx(2.0 * p.x).epsilon(1e-9));
    CHECK(g.sampleCubic(p) == doctest::Approx(p.x * p.x + 1.0 / 3.0).epsilon(1e-6));
  }
}

TEST_CASE("dense grid: cubic B-spline Hessian of a mixed quadratic") {
  DenseGrid g = makeField({8, 8, 8}, mixedField);
  glm::dvec3 p(3.4, 3.6, 4.2);
  glm::dmat3 h = g.hessianCubic(p);
  CHECK(std::abs(h[0][0]) < 1e-9);
  CHECK(std::abs(h[1][1]) < 1e-9);
  CHECK(h[2][2] == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(h[0][1] == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(h[1][0] == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(std::abs(h[0][2]) < 1e-9);
  glm::dvec3 grad = g.gradientCubic(p);
  CHECK(grad.x == doctest::Approx(p.y).epsilon(1e-9));
  CHECK(grad.y == doctest::Approx(p.x).epsilon(1e-9));
  CHECK(grad.z == doctest::Approx(p.z).epsilon(1e-9));
}

TEST_CASE("dense grid: background outside the array") {
  DenseGrid g = makeField({4, 4, 4}, linearField, 7.0f);
  CHECK(g.value(-1, 0, 0) == 7.0f);
  CHECK(g.value(0, 4, 0) == 7.0f);
  CHECK(g.sampleTrilinear({-5.0, 1.0, 1.0}) == 7.0f);
  CHECK(g.sampleTrilinear({1.0, 1.0, 100.0}) == 7.0f);
  CHECK(g.sampleCubic({-5.0, 1.0, 1.0}) == 7.0f);
  CHECK(g.sampleCubic({1.0, 9.0, 1.0}) == 7.0f);
  CHECK(g.gradientCubic({1.0, 9.0, 1.0}) == glm::dvec3(0.0));
  // Half a cell beyond the last centre, trilinear blends the edge value with the background.
  const double edge = linearField(3, 1, 1);
  CHECK(g.sampleTrilinear({3.5, 1.0, 1.0}) == doctest::Approx(0.5 * edge + 0.5 * 7.0));
  DenseGrid none;
  CHECK(none.sampleTrilinear({0.0, 0.0, 0.0}) == 0.0f);
  CHECK(none.sampleCubic({0.0, 0.0, 0.0}) == 0.0f);
}

TEST_CASE("dense grid: transform, voxel size and world bounds over outer faces") {
  glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(1.0, 2.0, 3.0)) *
                 glm::scale(glm::dmat4(1.0), glm::dvec3(0.5, 0.25, 2.0));
  DenseGrid g({4, 8, 2}, m);
  glm::dvec3 vs = g.voxelSize();
  CHECK(vs.x == doctest::Approx(0.5));
  CHECK(vs.y == doctest::Approx(0.25));
  CHECK(vs.z == doctest::Approx(2.0));
  auto b = g.worldBounds();
  CHECK(b.lo.x == doctest::Approx(1.0 - 0.25));
  CHECK(b.hi.x == doctest::Approx(1.0 + 3.5 * 0.5));
  CHECK(b.lo.y == doctest::Approx(2.0 - 0.125));
  CHECK(b.hi.y == doctest::Approx(2.0 + 7.5 * 0.25));
  CHECK(b.lo.z == doctest::Approx(3.0 - 1.0));
  CHECK(b.hi.z == doctest::Approx(3.0 + 1.5 * 2.0));
  glm::dvec4 back = g.worldToIndex() * g.indexToWorld() * glm::dvec4(1.5, 2.5, 0.5, 1.0);
  CHECK(back.x == doctest::Approx(1.5));
  CHECK(back.y == doctest::Approx(2.5));
  CHECK(back.z == doctest::Approx(0.5));
  CHECK(DenseGrid().worldBounds().empty());
}

TEST_CASE("dense grid: range skips and counts non-finite values") {
  DenseGrid g({3, 1, 1}, glm::dmat4(1.0));
  g.at(0, 0, 0) = -2.0f;
  g.at(1, 0, 0) = std::numeric_limits<float>::quiet_NaN();
  g.at(2, 0, 0) = 5.0f;
  auto r = g.range();
  CHECK(r.min == -2.0);
  CHECK(r.max == 5.0);
  CHECK(r.nonFinite == 1);
  g.at(2, 0, 0) = std::numeric_limits<float>::infinity();
  CHECK(g.range().nonFinite == 2);
}
