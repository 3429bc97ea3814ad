#pragma once
/// Storage and deterministic reductions for the builtin smoke solver.
///
/// Conventions: arrays are x-fastest (index = (k·ny + j)·nx + i). Cell (i,j,k) of the solver
/// lattice has its centre at cell-index position (i,j,k); the MAC face u(i,j,k) sits at
/// (i−½, j, k), v(i,j,k) at (i, j−½, k), w(i,j,k) at (i, j, k−½). Values are double precision.
///
/// Determinism: every reduction splits the range into fixed blocks of kReduceBlock items,
/// reduces each block sequentially (in parallel across blocks) and then combines the block
/// results sequentially in block order, so the result never depends on the thread count.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "util/parallel.h"

namespace plume::scene::builtin {

/// A dense 3D array of doubles.
struct Field3 {
  glm::ivec3 n{0};
  std::vector<double> v;

  Field3() = default;
  explicit Field3(glm::ivec3 dims, double value = 0.0) : n(dims), v(std::size_t(dims.x) * dims.y * dims.z, value) {}

  std::int64_t size() const { return std::int64_t(v.size()); }
  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * n.y + j) * n.x + i; }
  double& at(int i, int j, int k) { return v[index(i, j, k)]; }
  double at(int i, int j, int k) const { return v[index(i, j, k)]; }
  /// Value with indices clamped into the array.
  double clamped(int i, int j, int k) const {
    return at(std::clamp(i, 0, n.x - 1), std::clamp(j, 0, n.y - 1), std::clamp(k, 0, n.z - 1));
  }
  void fill(double value) { std::fill(v.begin(), v.end(), value); }
};

/// Items per reduction block (fixed: independent of the thread count).
inline constexpr std::int64_t kReduceBlock = 4096;

/// Loops over fewer cells than this run on the calling thread: below it the cost of waking
/// workers exceeds the work (coarse multigrid levels, small test grids).
inline constexpr std::int64_t kParallelCells = 32768;
/// Cells per parallel chunk (at least).
inline constexpr std::int64_t kChunkCells = 8192;

/// Calls body(k) for k in [0, slices), each slice holding cellsPerSlice cells; parallel (through
/// parallelFor) only when the loop is large. Bodies must write disjoint cells.
template <typename Body>
void forSlices(const RunContext& ctx, std::int64_t slices, std::int64_t cellsPerSlice, Body&& body) {
  if (slices * cellsPerSlice < kParallelCells) {
    ctx.cancel.check();
    for (std::int64_t k = 0; k < slices; ++k) body(k);
    return;
  }
  const std::int64_t grain = std::max<std::int64_t>(1, kChunkCells / std::max<std::int64_t>(1, cellsPerSlice));
  parallelFor(ctx, 0, slices, body, grain);
}

/// Calls body(i) for i in [0, count) (flat loop over cells), parallel only when large.
template <typename Body>
void forCells(const RunContext& ctx, std::int64_t count, Body&& body) {
  if (count < kParallelCells) {
    ctx.cancel.check();
    for (std::int64_t i = 0; i < count; ++i) body(i);
    return;
  }
  parallelFor(ctx, 0, count, body, kChunkCells);
}

/// Calls body(b) for every reduction block of a range of count items.
template <typename Body>
void forBlocks(const RunContext& ctx, std::int64_t count, Body&& body) {
  const std::int64_t blocks = (count + kReduceBlock - 1) / kReduceBlock;
  if (count < kParallelCells) {
    for (std::int64_t b = 0; b < blocks; ++b) body(b);
    return;
  }
  parallelFor(ctx, 0, blocks, body, std::max<std::int64_t>(1, kChunkCells / kReduceBlock));
}

/// Deterministic sum of term(i) for i in [0, count).
template <typename Term>
double deterministicSum(const RunContext& ctx, std::int64_t count, Term&& term) {
  const std::int64_t blocks = (count + kReduceBlock - 1) / kReduceBlock;
  std::vector<double> partial(std::size_t(std::max<std::int64_t>(blocks, 0)), 0.0);
  forBlocks(ctx, count, [&](std::int64_t b) {
    const std::int64_t end = std::min(count, (b + 1) * kReduceBlock);
    double s = 0.0;
    for (std::int64_t i = b * kReduceBlock; i < end; ++i) s += term(i);
    partial[std::size_t(b)] = s;
  });
  double total = 0.0;
  for (double s : partial) total += s;
  return total;
}

/// Deterministic maximum of term(i) for i in [0, count) (0 for an empty range).
template <typename Term>
double deterministicMax(const RunContext& ctx, std::int64_t count, Term&& term) {
  const std::int64_t blocks = (count + kReduceBlock - 1) / kReduceBlock;
  std::vector<double> partial(std::size_t(std::max<std::int64_t>(blocks, 0)), 0.0);
  forBlocks(ctx, count, [&](std::int64_t b) {
    const std::int64_t end = std::min(count, (b + 1) * kReduceBlock);
    double m = 0.0;
    for (std::int64_t i = b * kReduceBlock; i < end; ++i) m = std::max(m, term(i));
    partial[std::size_t(b)] = m;
  });
  double best = 0.0;
  for (double m : partial) best = std::max(best, m);
  return best;
}

/// Maximum absolute value of a field.
inline double maxAbs(const RunContext& ctx, const Field3& f) {
  return deterministicMax(ctx, f.size(), [&](std::int64_t i) { return std::abs(f.v[std::size_t(i)]); });
}

}  // namespace plume::scene::builtin
