/// Benchmark of temporally coherent stroke generation (paper §9, core/strokes/generator.h).
///
/// Synthetic 512² attribute fields — a smooth swirling orientation (three vortices), width
/// ~0.01–0.04 and length ~0.02–0.19 canvas units before the factors (RisingSmoke's annotation
/// range), a blob-shaped mask, a slow velocity field (rotation about the blob plus an upward
/// drift) — at a 1024² canvas with the RisingSmoke stroke settings (the StrokeSettings defaults),
/// procedural brush footprints of 433:204 aspect (full, and shrunk 0.85× length, 0.68× height),
/// 10 frames. The blob mask covers part of the canvas, so the fields' width and length are
/// scaled ×0.7 to reach ~50k strokes (the released tool's 48.6k on a full canvas) and further
/// (×0.48) for ~80k (the paper's figure).
/// Per frame: strokes, inserted, deleted (hidden / degenerate), void ratio, seconds per phase.
/// Reference: the released binary takes ~21 s/frame for 48.6k strokes on this kind of machine
/// (spec strokes.md §17); the target is ≤ 1 s for 50k on the first frame (2 cores).
///
/// Usage: bench_strokes [--frames N] [--threads N] [--canvas N] [--fields N]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "strokes/generator.h"
#include "util/error.h"

using namespace plume;
using namespace plume::strokes;

namespace {

BrushAtlas blob(float lengthFrac, float heightFrac) {
  const int w = 433, h = 204;
  BrushAtlas b;
  b.width = w;
  b.height = h;
  b.alpha.resize(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = ((x + 0.5f) / w - 0.5f) / (0.5f * lengthFrac);
      const float v = ((y + 0.5f) / h - 0.5f) / (0.5f * heightFrac);
      b.alpha[std::size_t(y) * w + x] = std::clamp(3.0f * (1.0f - (u * u + v * v)), 0.0f, 1.0f);
    }
  return b;
}

StrokeFields syntheticFields(int n, double sizeScaleW, double sizeScaleL) {
  StrokeFields f;
  f.width = f.height = n;
  const std::size_t px = std::size_t(n) * n;
  f.color.resize(4 * px);
  for (auto* v : {&f.strokeWidth, &f.strokeLength, &f.orientationX, &f.orientationY, &f.velocityU, &f.velocityV, &f.mask})
    v->resize(px);
  const double vx[3] = {0.4, 0.62, 0.5}, vy[3] = {0.45, 0.55, 0.7}, vs[3] = {1.0, -0.8, 0.6};
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const std::size_t i = std::size_t(r) * n + c;
      const double x = (c + 0.5) / n, y = (n - r - 0.5) / n;
      double ox = 0.2, oy = 1.0, blobSum = 0.0;  // upward base flow plus three vortices
      for (int k = 0; k < 3; ++k) {
        const double dx = x - vx[k], dy = y - vy[k], r2 = dx * dx + dy * dy;
        const double g = std::exp(-r2 / 0.02);
        ox += -vs[k] * dy * g * 12.0;
        oy += vs[k] * dx * g * 12.0;
        blobSum += std::exp(-r2 / 0.06);
      }
      const double on = std::hypot(ox, oy);
      f.orientationX[i] = float(ox / on);
      f.orientationY[i] = float(oy / on);
      f.mask[i] = blobSum > 0.3 ? 1.0f : 0.0f;
      const double s = 0.5 + 0.5 * std::sin(9.0 * x + 4.0 * y) * std::cos(5.0 * y - 2.0 * x);
      f.strokeWidth[i] = float(sizeScaleW * (0.01 + 0.03 * s));
      f.strokeLength[i] = float(sizeScaleL * (0.02 + 0.17 * (1.0 - s)));
      f.color[4 * i + 0] = float(0.3 + 0.6 * x);
      f.color[4 * i + 1] = float(0.3 + 0.5 * s);
      f.color[4 * i + 2] = float(0.8 - 0.5 * y);
      f.color[4 * i + 3] = 1.0f;
      f.velocityU[i] = float(-0.05 * (y - 0.5));
      f.velocityV[i] = float(0.05 * (x - 0.5) + 0.02);
    }
  return f;
}

void runShot(const char* name, const StrokeFields& fields, const StrokeBrushes& brushes, int canvas, int frames,
             const RunContext& ctx) {
  const StrokeSettings settings;
  StrokeState state;
  std::printf("\n%s: %d² fields, %d² canvas, %d threads\n\n", name, fields.width, canvas, ctx.threads);
  std::printf("| frame | strokes | inserted | hidden | degenerate | attempts | void ratio | pts/stroke | rebuild s | "
              "occupancy s | fill s | hidden s | coverage s | total s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double sum = 0.0;
  for (int f = 1; f <= frames; ++f) {
    const FrameStrokes out = generateStrokes(state, f, fields, brushes, {canvas, canvas}, settings, ctx);
    const auto t = std::chrono::steady_clock::now();
    advectAnchors(state, fields, f + 1, settings, ctx);
    const double adv = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    const FrameStats& s = out.stats;
    sum += s.secondsTotal + adv;
    std::printf("| %d | %lld | %lld | %lld | %lld | %lld | %.4f | %.2f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n", f,
                (long long)s.strokes, (long long)s.inserted, (long long)s.deletedHidden,
                (long long)s.deletedDegenerate, (long long)s.attempts, s.voidRatio, s.meanPoints, s.secondsRebuild,
                s.secondsOccupancy, s.secondsFill, s.secondsHidden, s.secondsCoverage, s.secondsTotal + adv);
  }
  std::printf("\nmean %.3f s/frame (generation + advection)\n", sum / frames);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 10, threads = 2, canvas = 1024, fieldRes = 512;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc)
      frames = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--canvas" && i + 1 < argc)
      canvas = std::atoi(argv[++i]);
    else if (a == "--fields" && i + 1 < argc)
      fieldRes = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_strokes [--frames N] [--threads N] [--canvas N] [--fields N]\n");
      return 2;
    }
  }
  try {
    RunContext ctx;
    ctx.threads = threads;
    const StrokeBrushes brushes{blob(0.98f, 0.77f), blob(0.98f * 0.85f, 0.77f * 0.68f)};
    runShot("RisingSmoke-like sizes x0.7 (~50k strokes)", syntheticFields(fieldRes, 0.7, 0.7), brushes, canvas, frames, ctx);
    runShot("sizes x0.48 (~80k strokes)", syntheticFields(fieldRes, 0.48, 0.48), brushes, canvas, frames, ctx);
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_strokes: %s\n", e.what());
    return e.exitCode();
  }
  return 0;
}
