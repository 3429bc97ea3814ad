#include "strokes/generator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "strokes/void_pyramid.h"
#include "util/hash.h"
#include "util/parallel.h"

namespace plume::strokes {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point& t) {
  const auto now = Clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

/// `footprint`: an atlas of one tile serves any variant count and length levels.
void checkBrush(const BrushAtlas& b, const char* name, const StrokeSettings& s, int frame, bool footprint) {
  const ErrorContext ctx{.frame = frame, .key = std::string("/strokes/brush_") + name};
  if (b.width <= 0 || b.height <= 0 || b.alpha.size() != std::size_t(b.width) * b.height)
    throw InputError(fmt::format("the {} brush atlas is empty or malformed", name), ctx);
  const bool oneTile = footprint && b.variants == 1 && b.lengthLevels == 1;
  if (!oneTile && (b.variants != s.numTextures || b.lengthLevels != s.textureLengthMipmapLevel))
    throw InputError(fmt::format("the {} brush atlas has {} variants and {} length levels but the settings say "
                                 "num_textures = {}, texture_length_mipmap_level = {}",
                                 name, b.variants, b.lengthLevels, s.numTextures, s.textureLengthMipmapLevel),
                     ctx);
}

/// A stroke's occupancy footprint: the pixels of its (shrunk) brush with colour α × brush α.
void occupancyFootprint(const Stroke& s, const BrushAtlas& brush, Canvas c,
                        std::vector<std::pair<std::uint32_t, float>>& out) {
  out.clear();
  const float ca = s.color.a;
  rasterizeStroke(s, brush, c.width, c.height, [&](int px, int py, float a, float, float) {
    out.emplace_back(std::uint32_t(std::size_t(py) * c.width + px), ca * a);
  });
}

/// Over-composites a footprint into `alpha` (A ← A + α(1 − A)); calls onCross(pixel) for pixels
/// whose value reaches `threshold` with it.
template <typename OnCross>
void drawOccupancy(const std::vector<std::pair<std::uint32_t, float>>& footprint, std::vector<float>& alpha,
                   float threshold, OnCross&& onCross) {
  for (const auto& [pixel, a] : footprint) {
    float& dst = alpha[pixel];
    const bool before = dst >= threshold;
    dst += a * (1.0f - dst);
    if (!before && dst >= threshold) onCross(pixel);
  }
}

/// Canvas pixels whose centre samples mask ≥ ½.
std::vector<std::uint8_t> canvasMask(const FieldSampler& f, const StrokeFields& fields, Canvas c,
                                     const RunContext& ctx) {
  std::vector<std::uint8_t> in(std::size_t(c.width) * c.height, 1);
  if (fields.mask.empty()) return in;
  const double m = std::max(c.width, c.height);
  parallelFor(ctx, 0, c.height, [&](std::int64_t py) {
    for (int px = 0; px < c.width; ++px) {
      const glm::dvec2 p((px + 0.5) / m, (c.height - py - 0.5) / m);
      in[std::size_t(py) * c.width + px] = f.mask(p) >= 0.5f ? 1 : 0;
    }
  }, 16);
  return in;
}

/// One pixel of a stroke with the full and shrunk brush alphas (colour alpha applied).
struct Fragment {
  std::uint32_t pixel;
  float full, shrunk;
};

/// Rasterises strokes[0..n) (in the given visiting order) in parallel, chunk by chunk, and calls
/// apply(k, fragments) for each stroke sequentially in that order — deterministic whatever the
/// thread count, since only the per-stroke fragment lists are made in parallel.
/// Without `withShrunk` the shrunk alphas are left 0 and only full-brush fragments are listed.
template <typename Apply>
void forEachStrokeFragments(const std::vector<const Stroke*>& strokes, const StrokeBrushes& brushes, Canvas c,
                            const RunContext& ctx, Apply&& apply, bool withShrunk = true) {
  constexpr std::size_t kChunk = 2048;
  std::vector<std::vector<Fragment>> lists(std::min(kChunk, strokes.size()));
  for (std::size_t begin = 0; begin < strokes.size(); begin += kChunk) {
    const std::size_t end = std::min(strokes.size(), begin + kChunk);
    parallelFor(ctx, std::int64_t(begin), std::int64_t(end), [&](std::int64_t k) {
      const Stroke& s = *strokes[k];
      auto& list = lists[k - begin];
      list.clear();
      const BrushTile fullTile = brushes.full.tile(s.texId, s.mipLevel);
      const BrushTile shrunkTile = brushes.shrunk.tile(s.texId, s.mipLevel);
      forEachRibbonPixel(s, c.width, c.height, [&](int px, int py, float u, float v) {
        const float full = fullTile.sample(u, v);
        const float shrunk = withShrunk ? shrunkTile.sample(u, v) : 0.0f;
        if (full > 0.0f || shrunk > 0.0f)
          list.push_back({std::uint32_t(std::size_t(py) * c.width + px), s.color.a * full, s.color.a * shrunk});
      });
    }, 32);
    for (std::size_t k = begin; k < end; ++k) apply(k, lists[k - begin]);
  }
}

}  // namespace

std::vector<std::uint8_t> findVisibleStrokes(const std::vector<const Stroke*>& strokes, const StrokeBrushes& brushes,
                                             Canvas canvas, const StrokeSettings& settings) {
  std::vector<std::uint8_t> visibleFlags(strokes.size(), 0);
  std::vector<float> transmittance(std::size_t(canvas.width) * canvas.height, 1.0f);
  const float thrAlpha = float(settings.removeHiddenStrokesThrAlpha);
  const float thrContribution = float(settings.removeHiddenStrokesThrContribution);
  const std::vector<const Stroke*> topDown(strokes.rbegin(), strokes.rend());
  RunContext ctx;
  ctx.threads = 1;
  forEachStrokeFragments(topDown, brushes, canvas, ctx, [&](std::size_t k, const std::vector<Fragment>& frags) {
    bool visible = false;
    for (const Fragment& fr : frags)
      if (fr.full >= thrAlpha && transmittance[fr.pixel] > thrContribution) visible = true;
    for (const Fragment& fr : frags) transmittance[fr.pixel] *= 1.0f - fr.shrunk;
    visibleFlags[strokes.size() - 1 - k] = visible ? 1 : 0;
  });
  return visibleFlags;
}

double strokeLuminance(const glm::vec4& color) {
  auto lin = [](double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  const double y = 0.2126729 * lin(color.r) + 0.7151522 * lin(color.g) + 0.0721750 * lin(color.b);
  return 1.16 * std::cbrt(y) - 0.16;
}

FrameStrokes generateStrokes(StrokeState& state, int frame, const StrokeFields& fields, const StrokeBrushes& brushes,
                             Canvas canvas, const StrokeSettings& settings, const RunContext& ctx) {
  auto clock = Clock::now();
  const auto start = clock;
  settings.validate();
  fields.validate({.frame = frame});
  checkBrush(brushes.full, "full", settings, frame, true);
  checkBrush(brushes.shrunk, "shrunk", settings, frame, true);
  if (!brushes.look.alpha.empty()) checkBrush(brushes.look, "look", settings, frame, false);
  if (canvas.width < 1 || canvas.height < 1 || canvas.width > 65536 || canvas.height > 65536)
    throw InputError(fmt::format("stroke canvas {}×{} is outside 1..65536", canvas.width, canvas.height),
                     {.frame = frame});
  if (!state.anchors.empty() && state.frame != frame)
    throw InputError(fmt::format("stroke state holds anchor positions for frame {}, not frame {} (advect it first)",
                                 state.frame, frame),
                     {.frame = frame});

  FrameStrokes out;
  out.frame = frame;
  out.canvas = canvas;
  FrameStats& st = out.stats;
  st.frame = frame;
  const FieldSampler f(fields);
  const std::size_t pixels = std::size_t(canvas.width) * canvas.height;
  const float threshold = float(settings.occupancyThreshold);
  const double m = std::max(canvas.width, canvas.height);

  // 1. Rebuild existing strokes (parallel; each anchor independent).
  ctx.report(0.0, "strokes: rebuild");
  const std::size_t nOld = state.anchors.size();
  std::vector<Stroke> rebuilt(nOld);
  std::vector<std::uint8_t> ok(nOld, 0);
  parallelFor(ctx, 0, std::int64_t(nOld), [&](std::int64_t i) {
    const Anchor& a = state.anchors[i];
    ok[i] = buildStroke(f, settings, brushes.layout(), a.position, a.random, a.id, rebuilt[i]) ? 1 : 0;
  }, 256);
  std::vector<Anchor> anchors;
  std::vector<Stroke> strokes;
  anchors.reserve(nOld);
  strokes.reserve(nOld);
  for (std::size_t i = 0; i < nOld; ++i) {
    if (!ok[i]) continue;
    anchors.push_back(state.anchors[i]);
    strokes.push_back(std::move(rebuilt[i]));
  }
  rebuilt = {};
  st.deletedDegenerate = std::int64_t(nOld - anchors.size());
  const std::size_t nExisting = anchors.size();
  st.secondsRebuild = since(clock);

  // 2. Occupancy of the existing strokes (full brush) and the void pyramid.
  ctx.report(0.2, "strokes: occupancy");
  const std::vector<std::uint8_t> inMask = canvasMask(f, fields, canvas, ctx);
  std::vector<float> occupancy(pixels, 0.0f);
  {
    std::vector<const Stroke*> existing(strokes.size());
    for (std::size_t i = 0; i < strokes.size(); ++i) existing[i] = &strokes[i];
    forEachStrokeFragments(existing, brushes, canvas, ctx, [&](std::size_t, const std::vector<Fragment>& frags) {
      for (const Fragment& fr : frags) occupancy[fr.pixel] += fr.full * (1.0f - occupancy[fr.pixel]);
    }, /*withShrunk=*/false);
  }
  std::vector<std::uint8_t> isVoid(pixels);
  for (std::size_t i = 0; i < pixels; ++i) isVoid[i] = inMask[i] && occupancy[i] < threshold;
  VoidPyramid pyramid(isVoid, canvas.width, canvas.height);
  isVoid = {};
  st.secondsOccupancy = since(clock);

  // 3. Fill the void in batches: B positions drawn from the void as it stands, their strokes
  //    traced and their occupancy footprints rasterised in parallel, then taken in order — a
  //    candidate whose position an earlier one of the batch has covered meanwhile is dropped,
  //    so every accepted position is uniform over the void at its turn, as one-at-a-time
  //    sampling gives. B depends only on the void left, so the strokes do not depend on the
  //    thread count. Ids of dropped candidates stay unused.
  ctx.report(0.3, "strokes: fill");
  Rng rng(hashValues({std::uint64_t(settings.seed), 0x766f6964ull /* "void" */, std::uint64_t(std::int64_t(frame))}));
  std::int64_t previous = -1;
  int failures = 0;
  struct Candidate {
    int px = 0, py = 0;
    glm::vec2 position{0.0f};
    AnchorRandoms random{};
    std::uint64_t id = 0;
    bool built = false;
    Stroke stroke;
    std::vector<std::pair<std::uint32_t, float>> footprint;
  };
  std::vector<Candidate> batch;
  bool done = false;
  while (!done) {
    const std::int64_t left = pyramid.count();
    if (left == 0) break;
    const std::size_t size = std::size_t(std::clamp<std::int64_t>(left / 256, 1, 64));
    batch.resize(size);
    for (Candidate& c : batch) {
      pyramid.sample(rng.uniform(), c.px, c.py);
      c.position = glm::vec2(float((c.px + 0.5) / m), float((canvas.height - c.py - 0.5) / m));
      c.id = state.nextId++;
      c.random = anchorRandoms(settings, c.id);
    }
    parallelFor(ctx, 0, std::int64_t(size), [&](std::int64_t j) {
      Candidate& c = batch[std::size_t(j)];
      c.built = buildStroke(f, settings, brushes.layout(), c.position, c.random, c.id, c.stroke);
      if (c.built) occupancyFootprint(c.stroke, brushes.shrunk, canvas, c.footprint);
    }, 4);
    for (Candidate& c : batch) {
      if (!pyramid.isVoid(c.px, c.py)) continue;  // covered by an earlier candidate of this batch
      const std::int64_t remaining = pyramid.count();
      failures = remaining == previous ? failures + 1 : 0;
      previous = remaining;
      if (failures >= settings.consecutiveFailureMax) {
        done = true;
        break;
      }
      if ((++st.attempts & 1023) == 0) ctx.cancel.check();
      if (!c.built) continue;
      drawOccupancy(c.footprint, occupancy, threshold, [&](std::uint32_t pixel) {
        pyramid.occupy(int(pixel % std::uint32_t(canvas.width)), int(pixel / std::uint32_t(canvas.width)));
      });
      anchors.push_back({c.id, frame, c.position, c.random});
      strokes.push_back(std::move(c.stroke));
    }
  }
  st.inserted = std::int64_t(anchors.size() - nExisting);
  occupancy = {};
  st.secondsFill = since(clock);

  // 4. Draw order (spec §9); stable sorts keep ties in their previous order.
  std::vector<std::size_t> order(anchors.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::vector<double> lum;
  const SortType sort = settings.sort();
  if (sort == SortType::AddSortLuminance || sort == SortType::AllSortLuminance) {
    lum.resize(strokes.size());
    for (std::size_t i = 0; i < strokes.size(); ++i) lum[i] = strokeLuminance(strokes[i].color);
  }
  const auto sortBegin = sort == SortType::AddSortIndex || sort == SortType::AddSortLuminance
                             ? order.begin() + std::ptrdiff_t(nExisting)
                             : order.begin();
  if (sort == SortType::AddSortLuminance || sort == SortType::AllSortLuminance)
    std::stable_sort(sortBegin, order.end(), [&](std::size_t a, std::size_t b) { return lum[a] < lum[b]; });
  else
    std::stable_sort(sortBegin, order.end(),
                     [&](std::size_t a, std::size_t b) { return anchors[a].id < anchors[b].id; });
  st.secondsOrder = since(clock);

  // 5. Hidden strokes (spec §10): top to bottom, full-brush visibility against the remaining
  //    transmittance of the shrunk strokes above.
  ctx.report(0.7, "strokes: hidden");
  // The coverage of the kept strokes (a pixel is covered where one of them has colour α × full
  // α ≥ ½) is gathered in the same pass.
  std::vector<std::uint8_t> keep(order.size(), 1), covered(pixels, 0);
  {
    std::vector<const Stroke*> topDown(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) topDown[k] = &strokes[order[order.size() - 1 - k]];
    std::vector<float> transmittance(settings.removeHiddenStrokes ? pixels : 0, 1.0f);
    const float thrAlpha = float(settings.removeHiddenStrokesThrAlpha);
    const float thrContribution = float(settings.removeHiddenStrokesThrContribution);
    forEachStrokeFragments(topDown, brushes, canvas, ctx, [&](std::size_t k, const std::vector<Fragment>& frags) {
      bool visible = !settings.removeHiddenStrokes;
      if (!visible) {
        for (const Fragment& fr : frags) {
          if (fr.full >= thrAlpha && transmittance[fr.pixel] > thrContribution) {
            visible = true;
            break;
          }
        }
        for (const Fragment& fr : frags) transmittance[fr.pixel] *= 1.0f - fr.shrunk;
      }
      keep[order.size() - 1 - k] = visible ? 1 : 0;
      if (visible)
        for (const Fragment& fr : frags)
          if (fr.full >= 0.5f) covered[fr.pixel] = 1;
    });
  }
  state.anchors.clear();
  out.strokes.reserve(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (!keep[k]) {
      ++st.deletedHidden;
      continue;
    }
    (i < nExisting ? st.existingKept : st.insertedKept) += 1;
    state.anchors.push_back(anchors[i]);
    out.strokes.push_back(std::move(strokes[i]));
  }
  state.frame = frame;
  st.strokes = std::int64_t(out.strokes.size());
  st.secondsHidden = since(clock);

  // 6. Void ratio over the mask.
  std::size_t points = 0;
  for (const Stroke& s : out.strokes) points += s.points.size();
  std::size_t maskPixels = 0, voidPixels = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    if (!inMask[i]) continue;
    ++maskPixels;
    if (!covered[i]) ++voidPixels;
  }
  st.voidRatio = maskPixels ? double(voidPixels) / double(maskPixels) : 0.0;
  st.meanPoints = out.strokes.empty() ? 0.0 : double(points) / double(out.strokes.size());
  st.secondsCoverage = since(clock);
  st.secondsTotal = std::chrono::duration<double>(Clock::now() - start).count();
  ctx.report(1.0, "strokes: done");
  return out;
}

void advectAnchors(StrokeState& state, const StrokeFields& fields, int toFrame, const StrokeSettings& settings,
                   const RunContext& ctx) {
  settings.validate();
  fields.validate({.frame = state.frame});
  const double dt = double(toFrame - state.frame) / settings.fps / settings.advectionSubsteps;
  if (!fields.velocityU.empty() && dt != 0.0) {
    const FieldSampler f(fields);
    parallelFor(ctx, 0, std::int64_t(state.anchors.size()), [&](std::int64_t i) {
      glm::dvec2 q(state.anchors[i].position);
      for (int s = 0; s < settings.advectionSubsteps; ++s) {
        const glm::dvec2 q1 = q + dt * f.velocity(q);
        const glm::dvec2 q2 = 0.75 * q + 0.25 * q1 + 0.25 * dt * f.velocity(q1);
        q = (1.0 / 3.0) * q + (2.0 / 3.0) * q2 + (2.0 / 3.0) * dt * f.velocity(q2);
      }
      state.anchors[i].position = glm::vec2(q);
    }, 1024);
  }
  state.frame = toFrame;
}

}  // namespace plume::strokes
