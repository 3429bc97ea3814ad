#pragma once
/// The hierarchical "unoccupied pixel" set of the void-filling loop (spec strokes.md §7): a sum
/// pyramid over a square power-of-two grid covering the canvas (level 0 one cell per pixel, 1 =
/// void; padding cells 0). Sampling a uniformly random void pixel and occupying one pixel both
/// cost O(levels); cells are never re-activated.
#include <cstdint>
#include <vector>

namespace plume::strokes {

class VoidPyramid {
 public:
  /// `isVoid` has width·height entries, row-major (row 0 = top), non-zero = void.
  VoidPyramid(const std::vector<std::uint8_t>& isVoid, int width, int height);

  std::int64_t count() const { return levels_.empty() ? 0 : levels_.back()[0]; }
  bool isVoid(int px, int py) const { return base_[std::size_t(py) * size_ + px] != 0; }
  /// The void pixel with rank floor(u·count()) in the pyramid's order; false when none is left.
  bool sample(double u, int& px, int& py) const;
  /// Marks (px, py) occupied (no-op when it is not void).
  void occupy(int px, int py);

 private:
  int size_ = 1;                                   // side of level 0 (power of two)
  std::vector<std::uint8_t> base_;                 // level 0
  std::vector<std::vector<std::int32_t>> levels_;  // levels 1..top, side size_ >> l
};

}  // namespace plume::strokes
