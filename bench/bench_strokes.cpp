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

#include "bench_fields.h"
#include "strokes/generator.h"
#include "util/error.h"

using namespace plume;
using namespace plume::strokes;
using plume::bench::blobBrush;
using plume::bench::syntheticFields;

namespace {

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
    const StrokeBrushes brushes{blobBrush(0.98f, 0.77f), blobBrush(0.98f * 0.85f, 0.77f * 0.68f)};
    runShot("RisingSmoke-like sizes x0.7 (~50k strokes)", syntheticFields(fieldRes, 0.7, 0.7), brushes, canvas, frames, ctx);
    runShot("sizes x0.48 (~80k strokes)", syntheticFields(fieldRes, 0.48, 0.48), brushes, canvas, frames, ctx);
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_strokes: %s\n", e.what());
    return e.exitCode();
  }
  return 0;
}
