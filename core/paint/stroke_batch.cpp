#include "paint/stroke_batch.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "paint/pigment.h"
#include "strokes/raster.h"
#include "util/error.h"
#include "util/image.h"
#include "util/parallel.h"

namespace plume::paint {
namespace {

bool finite(glm::vec2 p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

/// What is wrong with a stroke, or empty.
std::string strokeProblem(const strokes::Stroke& s) {
  if (s.points.size() < 2) return fmt::format("has {} point(s), needs at least 2", s.points.size());
  for (const glm::vec2& p : s.points)
    if (!finite(p)) return "has a non-finite point";
  if (!std::isfinite(s.width) || s.width <= 0.0f) return fmt::format("width {} is not a positive number", s.width);
  for (int c = 0; c < 4; ++c)
    if (!std::isfinite(s.color[c])) return "colour is not finite";
  if (s.corners)
    for (const glm::vec3& c : *s.corners)
      if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b)) return "corner colour is not finite";
  if (!std::isfinite(s.texStart) || !std::isfinite(s.texEnd)) return "brush offsets are not finite";
  return {};
}

/// Number of distinct consecutive points (the ribbon's points, as makeRibbon counts them).
std::size_t distinctPoints(const strokes::Stroke& s) {
  std::size_t distinct = s.points.empty() ? 0 : 1;
  for (std::size_t i = 1; i < s.points.size(); ++i) distinct += s.points[i] != s.points[i - 1];
  return distinct >= 2 ? distinct : 0;
}

/// Per-thread scratch of one stroke's ribbon.
struct RibbonScratch {
  std::vector<glm::vec2> c, dir, tangent;
  std::vector<float> s;
};

}  // namespace

StrokeBatchLayout planStrokeBatch(const std::vector<strokes::Stroke>& strokes, const PaintSettings& settings,
                                  const RunContext& ctx) {
  const std::int64_t n = std::int64_t(strokes.size());

  // Validate (the lowest bad index is reported, whatever the thread count).
  std::atomic<std::int64_t> firstBad{n};
  parallelFor(
      ctx, 0, n,
      [&](std::int64_t i) {
        if (!strokeProblem(strokes[std::size_t(i)]).empty()) {
          std::int64_t cur = firstBad.load();
          while (i < cur && !firstBad.compare_exchange_weak(cur, i)) {
          }
        }
      },
      4096);
  if (firstBad < n) {
    const strokes::Stroke& s = strokes[std::size_t(firstBad.load())];
    throw InputError(fmt::format("stroke {} (anchor {}) {}", firstBad.load(), s.anchorId, strokeProblem(s)));
  }

  // Ribbon vertices: two per distinct point (−B side, +B side); two triangles per segment.
  StrokeBatchLayout layout;
  layout.floatsPerVertex = settings.style == PaintStyle::Transparent ? kPigmentVertexFloats : kBaseVertexFloats;
  layout.vertexOffsets.assign(std::size_t(n) + 1, 0);
  layout.indexOffsets.assign(std::size_t(n) + 1, 0);
  for (std::size_t i = 0; i < std::size_t(n); ++i) {
    const std::size_t verts = 2 * distinctPoints(strokes[i]);
    layout.vertexOffsets[i + 1] = layout.vertexOffsets[i] + verts;
    layout.indexOffsets[i + 1] = layout.indexOffsets[i] + (verts ? 3 * (verts - 2) : 0);  // 6 per segment
  }
  layout.vertexCount = layout.vertexOffsets.back();
  layout.indexCount = layout.indexOffsets.back();
  PLUME_CHECK_OP(layout.vertexCount, <, std::size_t(0xFFFFFFFFu));
  return layout;
}

StrokeBatch buildStrokeBatch(const std::vector<strokes::Stroke>& strokes, const PaintSettings& settings,
                             const PigmentModel* pigments, const RunContext& ctx) {
  const StrokeBatchLayout layout = planStrokeBatch(strokes, settings, ctx);
  StrokeBatch batch;
  batch.floatsPerVertex = layout.floatsPerVertex;
  batch.vertexCount = layout.vertexCount;
  batch.data.resize(layout.vertexCount * std::size_t(layout.floatsPerVertex));
  batch.indices.resize(layout.indexCount);
  writeStrokeBatch(strokes, settings, pigments, layout, batch.data.data(), batch.indices.data(), ctx);
  return batch;
}

void writeStrokeBatch(const std::vector<strokes::Stroke>& strokes, const PaintSettings& settings,
                      const PigmentModel* pigments, const StrokeBatchLayout& layout, float* vertices,
                      std::uint32_t* indices, const RunContext& ctx) {
  const bool transparent = settings.style == PaintStyle::Transparent;
  if (transparent && !pigments) throw InternalError("writeStrokeBatch: the transparent style needs a pigment model");
  PLUME_CHECK_OP(layout.vertexOffsets.size(), ==, strokes.size() + 1);
  const std::int64_t n = std::int64_t(strokes.size());
  const std::vector<std::size_t>& offsets = layout.vertexOffsets;
  const std::vector<std::size_t>& indexOffsets = layout.indexOffsets;
  const int stride = layout.floatsPerVertex;
  const float maxVariant = float(settings.brushVariants - 1), maxLevel = float(settings.brushLevels - 1);

  parallelFor(
      ctx, 0, n,
      [&](std::int64_t i) {
        const strokes::Stroke& st = strokes[std::size_t(i)];
        const std::size_t first = offsets[std::size_t(i)], count = offsets[std::size_t(i) + 1] - first;
        if (count == 0) return;
        thread_local RibbonScratch r;
        // The ribbon of spec §6.1, computed exactly as strokes::makeRibbon does (same operations,
        // same order), so GL coverage equals the CPU rasteriser's.
        r.c.clear();
        for (const glm::vec2& p : st.points)
          if (r.c.empty() || p != r.c.back()) r.c.push_back(p);
        const std::size_t np = r.c.size();
        r.dir.resize(np - 1);
        r.s.assign(np, 0.0f);
        for (std::size_t k = 0; k + 1 < np; ++k) {
          const glm::vec2 d = r.c[k + 1] - r.c[k];
          const float len = glm::length(d);
          r.dir[k] = d / len;
          r.s[k + 1] = r.s[k] + len;
        }
        const float total = r.s[np - 1];
        for (float& sk : r.s) sk = total > 0.0f ? sk / total : 0.0f;
        r.s[np - 1] = 1.0f;
        r.tangent.resize(np);
        for (std::size_t k = 0; k < np; ++k) {
          glm::vec2 t;
          if (k == 0)
            t = r.dir[0];
          else if (k == np - 1)
            t = r.dir[np - 2];
          else {
            t = 0.5f * (r.dir[k] + r.dir[k - 1]);
            const float len = glm::length(t);
            t = len > 0.0f ? t / len : r.dir[k];
          }
          r.tangent[k] = t;
        }
        const float half = 0.5f * st.width;

        // The colour (transparent: its latent) at the ribbon's corners; a one-coloured stroke has
        // four equal corners. Vertices mix them bilinearly at their (s, v), as the CPU references do.
        auto linear = [](glm::vec3 c) {
          return glm::vec3(srgbToLinear(std::clamp(c.r, 0.0f, 1.0f)), srgbToLinear(std::clamp(c.g, 0.0f, 1.0f)),
                           srgbToLinear(std::clamp(c.b, 0.0f, 1.0f)));
        };
        const float alpha = std::clamp(st.color.a, 0.0f, 1.0f);
        std::array<glm::vec3, 4> corner;  // linear RGB, or (transparent) the latent's residual
        std::array<glm::vec4, 4> concentration{};
        const std::size_t corners = st.corners ? 4 : 1;
        for (std::size_t i = 0; i < corners; ++i) {
          corner[i] = linear(st.corners ? (*st.corners)[i] : glm::vec3(st.color));
          if (transparent) {
            const PigmentLatent z = pigments->encode(corner[i]);
            corner[i] = glm::vec3(z.residual[0], z.residual[1], z.residual[2]);
            concentration[i] = glm::vec4(z.c[0], z.c[1], z.c[2], z.c[3]);
          }
        }
        const float variant = std::clamp(float(st.texId), 0.0f, maxVariant);
        const float level = std::clamp(float(st.mipLevel), 0.0f, maxLevel);
        float* out = vertices + first * std::size_t(stride);
        for (std::size_t k = 0; k < np; ++k) {
          const glm::vec2 side(r.tangent[k].y, -r.tangent[k].x);
          const float u = strokes::brushU(st, r.s[k]);
          for (int plus = 0; plus < 2; ++plus, out += stride) {
            glm::vec3 color = corner[0];
            glm::vec4 c = concentration[0];
            if (corners == 4) {
              const auto w = strokes::cornerWeights(r.s[k], float(plus));
              color = glm::vec3(0.0f), c = glm::vec4(0.0f);
              for (std::size_t i = 0; i < 4; ++i) color += w[i] * corner[i], c += w[i] * concentration[i];
            }
            const glm::vec2 pos = r.c[k] + (plus ? half : -half) * side;
            const float values[kPigmentVertexFloats] = {
                pos.x,       pos.y,       u,           float(plus), color.r,        color.g,
                color.b,     alpha,       variant,     level,       r.tangent[k].x, r.tangent[k].y,
                c[0],        c[1],        c[2],        c[3]};
            std::copy(values, values + stride, out);
          }
        }
        std::uint32_t* idx = indices + indexOffsets[std::size_t(i)];
        for (std::size_t k = 0; k + 1 < np; ++k) {  // (k,−) (k+1,−) (k+1,+) and (k,−) (k+1,+) (k,+)
          const auto m0 = std::uint32_t(first + 2 * k), p0 = m0 + 1, m1 = m0 + 2, p1 = m0 + 3;
          const std::uint32_t tri[6] = {m0, m1, p1, m0, p1, p0};
          idx = std::copy(tri, tri + 6, idx);
        }
      },
      256);
}

}  // namespace plume::paint
