#pragma once
/// Dense scalar and vector grids over a volume's active bounding box: the one sampling
/// representation every later stage uses (no OpenVDB accessors in hot loops).
///
/// Conventions: values sit at cell centres. Index space puts the centre of cell (i,j,k) at the
/// point (i,j,k); `indexToWorld` maps index space to world space (any affine map). Outside the
/// array a grid returns its `background` value. Samplers take index-space positions.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace plume::scene {

/// Axis-aligned box in world or index space.
struct Box3 {
  glm::dvec3 lo{1e300};
  glm::dvec3 hi{-1e300};
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void extend(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  glm::dvec3 size() const { return empty() ? glm::dvec3(0) : hi - lo; }
};

/// Value range of a grid's array (finite values only) and the count of non-finite values.
struct ValueRange {
  double min = 0.0;
  double max = 0.0;
  std::int64_t nonFinite = 0;
};

class DenseGrid {
 public:
  DenseGrid() = default;
  DenseGrid(glm::ivec3 dims, const glm::dmat4& indexToWorld, float background = 0.0f);

  glm::ivec3 dims() const { return dims_; }
  std::int64_t voxelCount() const { return std::int64_t(dims_.x) * dims_.y * dims_.z; }
  bool empty() const { return voxelCount() == 0; }
  float background() const { return background_; }
  /// Replaces the value returned outside the array (the stored values are unchanged).
  void setBackground(float b) { background_ = b; }

  const glm::dmat4& indexToWorld() const { return indexToWorld_; }
  const glm::dmat4& worldToIndex() const { return worldToIndex_; }
  void setIndexToWorld(const glm::dmat4& m);
  /// Edge lengths of one cell in world units (lengths of the transform's columns).
  glm::dvec3 voxelSize() const;
  /// World-space box of the cells' outer faces.
  Box3 worldBounds() const;

  std::size_t linearIndex(int i, int j, int k) const { return (std::size_t(k) * dims_.y + j) * dims_.x + i; }
  float& at(int i, int j, int k) { return data_[linearIndex(i, j, k)]; }
  float at(int i, int j, int k) const { return data_[linearIndex(i, j, k)]; }
  /// Value at a cell, background outside the array.
  float value(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x || j >= dims_.y || k >= dims_.z) return background_;
    return data_[linearIndex(i, j, k)];
  }
  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

  /// Trilinear interpolation at an index-space position.
  float sampleTrilinear(const glm::dvec3& p) const;
  /// Cubic B-spline approximation (C2, smooths by one cell) at an index-space position.
  float sampleCubic(const glm::dvec3& p) const;
  /// Gradient of the cubic B-spline in index space (d/di, d/dj, d/dk).
  glm::dvec3 gradientCubic(const glm::dvec3& p) const;
  /// Hessian of the cubic B-spline in index space (symmetric).
  glm::dmat3 hessianCubic(const glm::dvec3& p) const;
  /// Value, gradient and Hessian in one pass (index space).
  void evalCubic(const glm::dvec3& p, float* value, glm::dvec3* gradient, glm::dmat3* hessian) const;

  ValueRange range() const;

 private:
  glm::ivec3 dims_{0};
  glm::dmat4 indexToWorld_{1.0};
  glm::dmat4 worldToIndex_{1.0};
  float background_ = 0.0f;
  std::vector<float> data_;
};

/// Cell-centred vector field stored as three scalar grids on the same lattice.
struct VectorGrid {
  DenseGrid x, y, z;
  glm::ivec3 dims() const { return x.dims(); }
  bool empty() const { return x.empty(); }
  glm::dvec3 sampleTrilinear(const glm::dvec3& p) const {
    return {x.sampleTrilinear(p), y.sampleTrilinear(p), z.sampleTrilinear(p)};
  }
  glm::dvec3 at(int i, int j, int k) const { return {x.at(i, j, k), y.at(i, j, k), z.at(i, j, k)}; }
};

}  // namespace plume::scene
