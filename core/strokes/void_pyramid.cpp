#include "strokes/void_pyramid.h"

#include <algorithm>
#include <cmath>

namespace plume::strokes {

VoidPyramid::VoidPyramid(const std::vector<std::uint8_t>& isVoid, int width, int height) {
  while (size_ < std::max(width, height)) size_ *= 2;
  base_.assign(std::size_t(size_) * size_, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) base_[std::size_t(y) * size_ + x] = isVoid[std::size_t(y) * width + x] ? 1 : 0;
  for (int side = size_ / 2; side >= 1; side /= 2) {
    std::vector<std::int32_t> level(std::size_t(side) * side, 0);
    const int child = side * 2;
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        auto at = [&](int cx, int cy) -> std::int32_t {
          const std::size_t i = std::size_t(cy) * child + cx;
          return levels_.empty() ? base_[i] : levels_.back()[i];
        };
        level[std::size_t(y) * side + x] = at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1);
      }
    levels_.push_back(std::move(level));
  }
  if (levels_.empty()) levels_.push_back({std::int32_t(base_[0])});  // a 1×1 canvas
}

bool VoidPyramid::sample(double u, int& px, int& py) const {
  const std::int64_t total = count();
  if (total <= 0) return false;
  std::int64_t t = std::clamp<std::int64_t>(std::int64_t(std::floor(u * double(total))), 0, total - 1);
  int x = 0, y = 0;
  if (size_ == 1) {
    px = py = 0;
    return true;
  }
  // Walk from the 1×1 top down; at each level pick the child of (x, y) holding rank t.
  for (int l = int(levels_.size()) - 1; l >= 0; --l) {
    const int childSide = size_ >> l;
    const int order[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    int cx = 2 * x, cy = 2 * y;
    for (int k = 0; k < 4; ++k) {
      const int xx = 2 * x + order[k][0], yy = 2 * y + order[k][1];
      const std::size_t i = std::size_t(yy) * childSide + xx;
      const std::int64_t c = l == 0 ? base_[i] : levels_[l - 1][i];
      cx = xx;
      cy = yy;
      if (t < c) break;
      t -= c;
    }
    x = cx;
    y = cy;
  }
  px = x;
  py = y;
  return true;
}

void VoidPyramid::occupy(int px, int py) {
  std::uint8_t& cell = base_[std::size_t(py) * size_ + px];
  if (!cell) return;
  cell = 0;
  int x = px, y = py;
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    x /= 2;
    y /= 2;
    --levels_[l][std::size_t(y) * (size_ >> (l + 1)) + x];
  }
}

}  // namespace plume::strokes
