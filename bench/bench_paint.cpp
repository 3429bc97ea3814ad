// Painter speed (core/paint/painter.h): synthetic stroke sets like a RisingSmoke frame — strokes
// ≈ 15 px long and ≈ 9 px wide at 1024², 6 points each (step ≈ 0.003 canvas units), scattered
// uniformly with random directions, over a 512² undercoat — painted in each style. Prints wall
// seconds per phase and the process's CPU seconds per paint (all threads; on a busy machine
// cpu / cores bounds the wall time an idle one would take), medians of the runs. Needs a
// headless GL context (links plume_headless).
//   bench_paint [CANVAS=1024] [RUNS=3] [COUNTS=50000,80000]
//   bench_paint --pictures DIR   renders the pictures of docs/painting.md into DIR
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "gpu/headless/headless_context.h"
#include "paint/painter.h"
#include "util/error.h"
#include "util/hash.h"

namespace {

using namespace plume;

std::vector<strokes::Stroke> syntheticStrokes(int count) {
  const float px = 1.0f / 1024.0f;  // stroke sizes in pixels of a 1024² canvas (canvas units are resolution-free)
  std::vector<strokes::Stroke> out(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    Rng rng(hashValues({42, std::uint64_t(i)}));
    strokes::Stroke& s = out[std::size_t(i)];
    s.anchorId = std::uint64_t(i);
    const glm::vec2 c(float(rng.uniform()), float(rng.uniform()));
    const float angle = float(rng.uniform(0.0, 6.2831853));
    const float length = 15.0f * px * float(rng.uniform(0.7, 1.3));
    for (int k = 0; k <= 5; ++k) {
      const float t = (float(k) / 5.0f - 0.5f) * length;
      const float a = angle + 0.3f * float(k) / 5.0f;
      s.points.push_back(c + t * glm::vec2(std::cos(a), std::sin(a)));
    }
    s.width = 9.0f * px;
    s.length = length;
    s.color = glm::vec4(float(rng.uniform()), float(rng.uniform()), float(rng.uniform()), 1.0f);
  }
  return out;
}

/// Strokes along a swirl around the canvas centre, coloured like a warm plume over a cool sky,
/// dense enough to cover the canvas (the pictures of docs/painting.md).
std::vector<strokes::Stroke> swirlStrokes(float length, float width) {
  std::vector<strokes::Stroke> out;
  const int grid = int(1.6f / width);
  for (int j = 0; j < grid; ++j)
    for (int i = 0; i < grid; ++i) {
      Rng rng(hashValues({7, std::uint64_t(j), std::uint64_t(i)}));
      glm::vec2 p((float(i) + float(rng.uniform())) / float(grid), (float(j) + float(rng.uniform())) / float(grid));
      const glm::vec2 start = p;
      strokes::Stroke s;
      s.anchorId = std::uint64_t(j * grid + i);
      std::vector<glm::vec2> pts{p};
      for (int k = 0; k < 6; ++k) {  // trace the field
        const glm::vec2 r = p - glm::vec2(0.5f, 0.45f);
        glm::vec2 d = glm::normalize(glm::vec2(-r.y, r.x) + 0.35f * glm::vec2(0.0f, 1.0f));
        p += d * (length / 6.0f);
        pts.push_back(p);
      }
      s.points = pts;
      s.width = width * float(rng.uniform(0.8, 1.2));
      s.length = length;
      const float radius = glm::length(start - glm::vec2(0.5f, 0.45f));
      const float heat = std::clamp(1.0f - radius * 2.4f, 0.0f, 1.0f) + 0.08f * float(rng.uniform(-1.0, 1.0));
      const glm::vec3 sky(0.35f, 0.5f, 0.72f), smoke(0.82f, 0.78f, 0.72f), fire(0.95f, 0.55f, 0.2f);
      const glm::vec3 c = heat < 0.5f ? glm::mix(sky, smoke, heat * 2.0f) : glm::mix(smoke, fire, heat * 2.0f - 1.0f);
      s.color = glm::vec4(glm::clamp(c + 0.05f * float(rng.uniform(-1.0, 1.0)), 0.0f, 1.0f), 1.0f);
      out.push_back(std::move(s));
    }
  return out;
}

void renderPictures(const std::string& dir) {
  const std::vector<strokes::Stroke> strokes = swirlStrokes(0.09f, 0.03f);
  Image undercoat(8, 8, 4, 1.0f);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      undercoat.at(x, y, 0) = 0.45f, undercoat.at(x, y, 1) = 0.55f, undercoat.at(x, y, 2) = 0.7f;
    }
  struct Picture {
    const char* name;
    paint::PaintStyle style;
    const char* setting;
    const char* value;
  };
  const Picture pictures[] = {
      {"oil", paint::PaintStyle::Oil, "", ""},
      {"oil_strong_relief", paint::PaintStyle::Oil, "height_scale", "0.004"},
      {"pencil", paint::PaintStyle::Pencil, "undercoat_opacity", "0"},
      {"pencil_grainy", paint::PaintStyle::Pencil, "pencil_factor", "0.15"},
      {"charcoal", paint::PaintStyle::Charcoal, "undercoat_opacity", "0"},
      {"charcoal_soft", paint::PaintStyle::Charcoal, "charcoal_smudge", "0.5"},
      {"transparent", paint::PaintStyle::Transparent, "", ""},
      {"transparent_thin", paint::PaintStyle::Transparent, "opacity", "0.15"},
  };
  for (const Picture& pic : pictures) {
    paint::PaintSettings settings;
    settings.style = pic.style;
    settings.canvasWidth = settings.canvasHeight = 384;
    if (pic.style == paint::PaintStyle::Pencil || pic.style == paint::PaintStyle::Charcoal)
      settings.undercoatOpacity = 0.0;
    if (*pic.setting) paint::applyPaintSetting(settings, pic.setting, pic.value);
    paint::Painter painter(settings);
    Image image = paint::unpremultiply(painter.paint(strokes, &undercoat, RunContext{}));
    const std::string path = dir + "/" + pic.name + ".png";
    writeImage(path, image, /*encodeSrgb=*/true);
    std::printf("%s\n", path.c_str());
  }
}

/// CPU seconds of this process so far, all threads (llvmpipe's rasteriser threads included).
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc > 2 && std::string(argv[1]) == "--pictures") {
      auto context = gpu::createHeadlessContext();
      context->makeCurrent();
      renderPictures(argv[2]);
      return 0;
    }
    const int canvas = argc > 1 ? std::stoi(argv[1]) : 1024;
    const int runs = argc > 2 ? std::stoi(argv[2]) : 3;
    std::vector<int> counts{50000, 80000};
    if (argc > 3) {
      counts.clear();
      std::stringstream ss(argv[3]);
      for (std::string item; std::getline(ss, item, ',');) counts.push_back(std::stoi(item));
    }
    auto context = gpu::createHeadlessContext();
    context->makeCurrent();
    std::printf("# %s\n# canvas %d², median of %d runs, seconds\n", context->describe().c_str(), canvas, runs);
    std::printf("%-12s %7s %8s %8s %8s %8s %8s %8s\n", "style", "strokes", "build", "upload", "draw", "read", "total",
                "cpu");
    Image undercoat(512, 512, 4, 0.6f);
    for (int count : counts) {
      const std::vector<strokes::Stroke> strokes = syntheticStrokes(count);
      for (paint::PaintStyle style : {paint::PaintStyle::Oil, paint::PaintStyle::Pencil, paint::PaintStyle::Charcoal,
                                      paint::PaintStyle::Transparent}) {
        paint::PaintSettings settings;
        settings.style = style;
        settings.canvasWidth = settings.canvasHeight = canvas;
        paint::Painter painter(settings);
        std::vector<double> build, upload, draw, read, total, cpu;
        for (int r = 0; r < runs; ++r) {
          const double cpu0 = cpuSeconds();
          painter.paint(strokes, &undercoat, RunContext{});
          cpu.push_back(cpuSeconds() - cpu0);
          const paint::PaintTimings& t = painter.lastTimings();
          build.push_back(t.build), upload.push_back(t.upload), draw.push_back(t.draw), read.push_back(t.read);
          total.push_back(t.total());
        }
        std::printf("%-12s %7d %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n",
                    std::string(paint::paintStyleName(style)).c_str(), count, median(build), median(upload),
                    median(draw), median(read), median(total), median(cpu));
        std::fflush(stdout);
      }
    }
    return 0;
  } catch (const plume::Error& e) {
    std::fprintf(stderr, "bench_paint: %s\n", e.what());
    return e.exitCode();
  }
}
