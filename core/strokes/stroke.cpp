#include "strokes/stroke.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace plume::strokes {

Ribbon makeRibbon(const Stroke& stroke) {
  Ribbon ribbon;
  std::vector<glm::vec2> c;
  c.reserve(stroke.points.size());
  for (const glm::vec2& p : stroke.points)
    if (c.empty() || p != c.back()) c.push_back(p);
  const std::size_t n = c.size();
  if (n < 2) return ribbon;

  std::vector<glm::vec2> dir(n - 1);
  std::vector<float> s(n, 0.0f);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const glm::vec2 d = c[i + 1] - c[i];
    const float len = glm::length(d);
    dir[i] = d / len;
    s[i + 1] = s[i] + len;
  }
  const float total = s[n - 1];
  for (float& si : s) si = total > 0.0f ? si / total : 0.0f;
  s[n - 1] = 1.0f;

  std::vector<glm::vec2> side(n);  // B_i = T_i rotated by −90°
  for (std::size_t i = 0; i < n; ++i) {
    glm::vec2 t;
    if (i == 0)
      t = dir[0];
    else if (i == n - 1)
      t = dir[n - 2];
    else {
      t = 0.5f * (dir[i] + dir[i - 1]);
      const float len = glm::length(t);
      t = len > 0.0f ? t / len : dir[i];  // a full reversal: keep the outgoing direction
    }
    side[i] = glm::vec2(t.y, -t.x);
  }

  const float half = 0.5f * stroke.width;
  ribbon.positions.reserve(6 * (n - 1));
  ribbon.uv.reserve(6 * (n - 1));
  auto vertex = [&](std::size_t i, float v) {
    ribbon.positions.push_back(c[i] + (v > 0.5f ? half : -half) * side[i]);
    ribbon.uv.emplace_back(s[i], v);
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    vertex(i, 0.0f);
    vertex(i + 1, 0.0f);
    vertex(i + 1, 1.0f);
    vertex(i, 0.0f);
    vertex(i + 1, 1.0f);
    vertex(i, 1.0f);
  }
  ribbon.boundsMin = ribbon.boundsMax = ribbon.positions.front();
  for (const glm::vec2& p : ribbon.positions) {
    ribbon.boundsMin = glm::min(ribbon.boundsMin, p);
    ribbon.boundsMax = glm::max(ribbon.boundsMax, p);
  }
  return ribbon;
}

}  // namespace plume::strokes
