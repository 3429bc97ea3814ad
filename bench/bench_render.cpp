/// One frame of the §9 stage end to end — stroke generation (core/strokes/generator.h) plus
/// painting (core/paint/painter.h) — at a 1024² canvas: the time target (≤ 2 s per frame
/// for ~50k strokes, ≤ 3 s for ~80k, painting included).
///
/// Inputs: the synthetic fields of bench_fields.h (sizes scaled to reach ~50k and ~80k strokes),
/// the packing footprints of the default settings (strokes/footprint.h) and the builtin oil brush
/// as the look, the fields' colour as the undercoat; size scales 0.58 and 0.43 give ~50k and ~80k
/// strokes (until issue 16 the ragged oil brush packed: 1.5 and 1.17 gave those counts).
/// Per shot, F frames with advection between them; every frame's strokes are painted in each style. Each thread count runs in its
/// own child process (llvmpipe reads LP_NUM_THREADS when its first context is made; the stroke
/// generator gets the same count), one table row per (shot, threads): means over the frames of
/// strokes, generation phases, painting per style and generation + painting per style, plus the
/// slowest frame of each total.
///
/// `--per-frame` prints each frame's generation phases, paint timings and painted look to stderr.
/// The painted look per shot and style (issue 16) goes to stderr after each table row: strokes per
/// 1000 mask pixels, how many times the new-stroke footprints cover the mask, mean ΔE of the
/// painting from the transferred colour, and the most unpainted mask pixels in a frame.
///
/// Usage: bench_render [--frames N] [--threads 1,2] [--canvas N] [--fields N] [--scales 0.58,0.43]
///        [--per-frame]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "bench_fields.h"
#include "gpu/headless/headless_context.h"
#include "paint/brush_textures.h"
#include "paint/painter.h"
#include "project/paint_fidelity.h"
#include "strokes/footprint.h"
#include "strokes/generator.h"
#include "util/error.h"

using namespace plume;

namespace {

struct Options {
  int frames = 10, canvas = 1024, fieldRes = 512;
  std::vector<int> threads{1, 2};
  std::vector<double> scales{0.58, 0.43};
  bool perFrame = false;  ///< print each frame's phases and paint timings to stderr
};

constexpr paint::PaintStyle kStyles[] = {paint::PaintStyle::Oil, paint::PaintStyle::Pencil,
                                         paint::PaintStyle::Charcoal, paint::PaintStyle::Transparent};

double seconds(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void runShot(double scale, int threads, const Options& o, const strokes::StrokeBrushes& brushes,
             std::vector<paint::Painter>& painters) {
  const strokes::StrokeFields fields = bench::syntheticFields(o.fieldRes, scale, scale);
  Image undercoat(o.fieldRes, o.fieldRes, 4);
  undercoat.pixels = fields.color;
  const strokes::StrokeSettings settings;
  RunContext ctx;
  ctx.threads = threads;
  strokes::StrokeState state;
  double n = 0, rebuild = 0, occupancy = 0, fill = 0, hidden = 0, other = 0, gen = 0, genMax = 0;
  double paintSum[4] = {}, totalSum[4] = {}, totalMax[4] = {};
  struct Look {
    double density = 0.0, deltaE = 0.0, cover = 0.0;
    std::int64_t voidMax = 0;
  } look[4];
  for (int f = 1; f <= o.frames; ++f) {
    const strokes::FrameStrokes out =
        strokes::generateStrokes(state, f, fields, brushes, {o.canvas, o.canvas}, settings, ctx);
    const auto t = std::chrono::steady_clock::now();
    strokes::advectAnchors(state, fields, f + 1, settings, ctx);
    const strokes::FrameStats& s = out.stats;
    const double g = s.secondsTotal + seconds(t);
    if (o.perFrame)
      std::fprintf(stderr, "# frame %d: %zu strokes, rebuild %.3f occupancy %.3f fill %.3f hidden %.3f, generation %.3f\n", f,
                   s.strokes, s.secondsRebuild, s.secondsOccupancy, s.secondsFill, s.secondsHidden, g);
    n += double(s.strokes);
    rebuild += s.secondsRebuild, occupancy += s.secondsOccupancy, fill += s.secondsFill, hidden += s.secondsHidden;
    other += g - s.secondsRebuild - s.secondsOccupancy - s.secondsFill - s.secondsHidden;
    gen += g;
    genMax = std::max(genMax, g);
    for (std::size_t k = 0; k < painters.size(); ++k) {
      const Image painted = painters[k].paint(out.strokes, &undercoat, ctx);
      const double p = painters[k].lastTimings().total();
      const project::PaintFidelity fid = project::measurePaintFidelity(painted, painters[k].strokeLayer(), fields,
                                                                       out.strokes, settings, painters[k].settings());
      look[k].density += fid.strokesPerThousandMaskPixels / o.frames;
      look[k].deltaE += fid.meanDeltaE / o.frames;
      look[k].voidMax = std::max(look[k].voidMax, fid.voidPixels);
      look[k].cover += fid.footprintCover / o.frames;
      if (o.perFrame)
        std::fprintf(stderr, "#   frame %d %s: %.1f strokes per 1000 mask px, mean dE %.2f, %lld unpainted mask px\n", f,
                     std::string(paint::paintStyleName(kStyles[k])).c_str(), fid.strokesPerThousandMaskPixels,
                     fid.meanDeltaE, (long long)fid.voidPixels);
      if (o.perFrame) {
        const auto& t = painters[k].lastTimings();
        std::fprintf(stderr, "#   frame %d %s: build %.3f upload %.3f draw %.3f read %.3f\n", f,
                     std::string(paint::paintStyleName(kStyles[k])).c_str(), t.build, t.upload, t.draw, t.read);
      }
      paintSum[k] += p;
      totalSum[k] += g + p;
      totalMax[k] = std::max(totalMax[k], g + p);
    }
  }
  const double F = o.frames;
  std::printf("| %.2f | %d | %.0f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |", scale, threads, n / F,
              rebuild / F, occupancy / F, fill / F, hidden / F, other / F, gen / F, genMax);
  for (int k = 0; k < 4; ++k) std::printf(" %.3f |", paintSum[k] / F);
  for (int k = 0; k < 4; ++k) std::printf(" %.2f / %.2f |", totalSum[k] / F, totalMax[k]);
  std::printf("\n");
  // The painted look (issue 16), on stderr beside the timing table.
  for (int k = 0; k < 4; ++k)
    std::fprintf(stderr, "# look, scale %.2f, %s: %.1f strokes per 1000 mask px (footprints cover the mask %.2f×), "
                 "mean dE %.2f from the transferred colour, at most %lld unpainted mask px in a frame\n",
                 scale, std::string(paint::paintStyleName(kStyles[k])).c_str(), look[k].density, look[k].cover,
                 look[k].deltaE, (long long)look[k].voidMax);
  std::fflush(stdout);
}

/// The child process of one thread count: its own GL context, painters and shots.
int runThreads(int threads, const Options& o) {
  setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
  auto context = gpu::createHeadlessContext();
  context->makeCurrent();
  const strokes::StrokeSettings packing;
  strokes::StrokeBrushes brushes{strokes::ellipseFootprint({packing.footprintAcross, packing.footprintAlong}),
                                 strokes::ellipseFootprint({packing.occupancyAcross, packing.occupancyAlong}),
                                 strokes::BrushAtlas::fromImage(paint::loadBuiltinTexture(paint::BuiltinTexture::OilColor))};
  std::vector<paint::Painter> painters;
  for (paint::PaintStyle style : kStyles) {
    paint::PaintSettings ps;
    ps.style = style;
    ps.canvasWidth = ps.canvasHeight = o.canvas;
    painters.emplace_back(ps);
  }
  if (threads == o.threads.front()) std::fprintf(stderr, "# %s\n", context->describe().c_str());
  for (double scale : o.scales) runShot(scale, threads, o, brushes, painters);
  return 0;
}

template <typename T>
std::vector<T> parseList(const std::string& text) {
  std::vector<T> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(T(std::stod(item)));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool hasValue = i + 1 < argc;
    if (a == "--frames" && hasValue)
      o.frames = std::atoi(argv[++i]);
    else if (a == "--canvas" && hasValue)
      o.canvas = std::atoi(argv[++i]);
    else if (a == "--fields" && hasValue)
      o.fieldRes = std::atoi(argv[++i]);
    else if (a == "--threads" && hasValue)
      o.threads = parseList<int>(argv[++i]);
    else if (a == "--scales" && hasValue)
      o.scales = parseList<double>(argv[++i]);
    else if (a == "--per-frame")
      o.perFrame = true;

    else {
      std::fprintf(stderr, "usage: bench_render [--frames N] [--threads 1,2] [--canvas N] [--fields N] "
                           "[--scales 0.58,0.43] [--per-frame]\n");
      return 2;
    }
  }
  std::printf("%d² canvas, %d² fields, %d frames; seconds per frame (means; max = slowest frame)\n\n", o.canvas,
              o.fieldRes, o.frames);
  std::printf("| size scale | threads | strokes | rebuild | occupancy | fill | hidden | other | generation | gen max "
              "| paint oil | paint pencil | paint charcoal | paint transparent | oil total / max | pencil total / max "
              "| charcoal total / max | transparent total / max |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  for (int threads : o.threads) {
    const pid_t pid = fork();
    if (pid == 0) {
      try {
        std::_Exit(runThreads(threads, o));
      } catch (const Error& e) {
        std::fprintf(stderr, "bench_render: %s\n", e.what());
        std::fflush(stderr);
        std::_Exit(e.exitCode());
      }
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
  }
  return 0;
}
