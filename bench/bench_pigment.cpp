// Pigment model figures: build time, primaries, residual sizes over sRGB, encode/decode speed,
// a few reference mixes. Prints a table; never asserts timings.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "paint/color_optimization.h"
#include "paint/pigment.h"
#include "paint/transparent.h"
#include "support/synthetic_strokes.h"
#include "util/image.h"

using namespace plume;
using Clock = std::chrono::steady_clock;

namespace {
double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
glm::vec3 fromSrgb(float r, float g, float b) {
  return {srgbToLinear(r), srgbToLinear(g), srgbToLinear(b)};
}
std::string srgbText(glm::vec3 c) {
  auto e = [](float v) {
    return int(std::lround(std::clamp(linearToSrgb(std::clamp(v, 0.0f, 1.0f)), 0.0f, 1.0f) * 255));
  };
  return fmt::format("({:3d},{:3d},{:3d})", e(c.r), e(c.g), e(c.b));
}
using test::smoothField;
using test::softBrush;

// `layers` average stroke layers per pixel of ~lengthPx × 0.45·lengthPx strokes, random orientation.
std::vector<strokes::Stroke> randomStrokes(int canvas, float lengthPx, double layers, const Image& field) {
  const int count = int(layers * canvas * canvas / (lengthPx * 0.45f * lengthPx));
  return test::randomStrokes(count, canvas, lengthPx, field);
}

// Production-size strokes: `count` strokes of width 0.006 and length 0.016 canvas units along a
// smooth direction field with a little jitter, centres uniform, coloured by `field` at their centre.
std::vector<strokes::Stroke> productionStrokes(int count, const Image& field) {
  return test::alignedStrokes(count, 0.008f, 0.006f, field);
}

// `bench_pigment production [count [threads [iterations [solver_iterations]]]]`: the 1024^2
// production case at opacity 0.35 over white, for 30k and 50k strokes and 1 and 2 threads unless given.
int production(int argc, char** argv) {
  const std::vector<int> counts = argc > 2 ? std::vector<int>{std::atoi(argv[2])} : std::vector<int>{30000, 50000};
  const std::vector<int> threads = argc > 3 ? std::vector<int>{std::atoi(argv[3])} : std::vector<int>{1, 2};
  auto t0 = Clock::now();
  paint::PigmentModel::standard();
  fmt::print("model build: {:.3f} s\n", secondsSince(t0));
  const Image field = smoothField(256, 256);
  const auto brush = softBrush();
  for (int count : counts)
    for (int t : threads) {
      auto strokes = productionStrokes(count, field);
      RunContext ctx;
      ctx.threads = t;
      paint::ColorOptimizationSettings settings;
      if (argc > 4) settings.iterations = std::atoi(argv[4]);
      if (argc > 5) settings.solverIterations = std::atoi(argv[5]);
      const auto r = paint::optimizeStrokeColors(strokes, brush, 1024, 1024, field, glm::vec3(1.0f), settings, ctx);
      fmt::print(
          "1024^2, {} strokes 0.006 x 0.016, opacity {}, {} thread(s): mean dE {:.3f} -> {:.3f} ({:.1f}%), {} it, "
          "{:.2f} s, {} px\n",
          count, settings.opacity, t, r.meanDeltaEBefore, r.meanDeltaEAfter,
          100.0 * r.meanDeltaEAfter / r.meanDeltaEBefore, r.iterations, r.seconds, r.pixels);
    }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "production") return production(argc, argv);
  if (argc > 2 && std::string(argv[1]) == "write-table") {  // regenerates resources/embed/pigment_table_33.u16
    auto t0 = Clock::now();
    const paint::PigmentModel fresh(paint::standardPigments());
    const std::string bytes = fresh.encodedTable();
    std::FILE* f = std::fopen(argv[2], "wb");
    if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) return 1;
    std::fclose(f);
    fmt::print("solved the {}^3 table in {:.3f} s, wrote {} bytes to {}\n", paint::PigmentModel::kTableSize,
               secondsSince(t0), bytes.size(), argv[2]);
    return 0;
  }
  if (argc > 1) {
    const int canvas = std::atoi(argv[1]);
    const double layers = argc > 2 ? std::atof(argv[2]) : 2.0;
    paint::ColorOptimizationSettings settings;
    if (argc > 3) settings.opacity = std::atof(argv[3]);
    if (argc > 4) settings.iterations = std::atoi(argv[4]);
    if (argc > 5) settings.regularization = std::atof(argv[5]);
    const glm::vec3 bg = argc > 6 ? glm::vec3(float(std::atof(argv[6]))) : glm::vec3(1.0f);
    const Image field = smoothField(128, 128);
    auto strokes = randomStrokes(canvas, 15.0f, layers, field);
    RunContext ctx;
    const auto r = paint::optimizeStrokeColors(strokes, softBrush(), canvas, canvas, field, bg, settings, ctx);
    fmt::print(
        "canvas {}^2, {} strokes of 15 px, {:.2f} layers/px, opacity {}, bg {}: mean dE {:.3f} -> {:.3f} ({:.1f}%), {} "
        "it, {:.2f} s, {} px\n",
        canvas, strokes.size(), layers, settings.opacity, bg.r, r.meanDeltaEBefore, r.meanDeltaEAfter,
        100.0 * r.meanDeltaEAfter / r.meanDeltaEBefore, r.iterations, r.seconds, r.pixels);
    return 0;
  }
  auto t0 = Clock::now();
  const auto& model = paint::PigmentModel::standard();
  fmt::print("model build (standard, embedded table {}^3): {:.3f} s\n", paint::PigmentModel::kTableSize,
             secondsSince(t0));
  t0 = Clock::now();
  const paint::PigmentModel solved(paint::standardPigments());
  fmt::print("model build (table solved): {:.3f} s\n", secondsSince(t0));

  for (int p = 0; p < 4; ++p) {
    float c[4] = {0, 0, 0, 0};
    c[p] = 1.0f;
    const glm::vec3 pure = model.mixtureRgb(c);
    c[0] = 0.5f, c[p] = p == 0 ? 1.0f : 0.5f;
    const glm::vec3 tint = model.mixtureRgb(c);
    fmt::print("primary {:22s} masstone sRGB {}  50% white {}\n", model.pigments()[p].name, srgbText(pure),
               srgbText(tint));
  }

  // Residual sizes over a 17^3 sRGB grid.
  double sum = 0.0, worst = 0.0, roundTrip = 0.0;
  int count = 0, large = 0;
  for (int i = 0; i <= 16; ++i)
    for (int j = 0; j <= 16; ++j)
      for (int k = 0; k <= 16; ++k) {
        const glm::vec3 x = fromSrgb(i / 16.0f, j / 16.0f, k / 16.0f);
        const auto z = model.encode(x);
        const double r = std::sqrt(double(z.residual[0]) * z.residual[0] + double(z.residual[1]) * z.residual[1] +
                                   double(z.residual[2]) * z.residual[2]);
        sum += r, worst = std::max(worst, r), large += r > 0.05, ++count;
        const glm::vec3 d = model.decode(z) - x;
        roundTrip = std::max(roundTrip, double(std::max({std::abs(d.r), std::abs(d.g), std::abs(d.b)})));
      }
  fmt::print("residual |r| over 17^3 sRGB grid (linear RGB): mean {:.4f}, max {:.4f}, >0.05: {:.1f}%\n", sum / count,
             worst, 100.0 * large / count);
  fmt::print("round trip max |decode(encode(x)) - x|: {:.2e}\n", roundTrip);

  struct Pair {
    const char* name;
    glm::vec3 a, b;
  };
  const Pair pairs[] = {
      {"blue + yellow", fromSrgb(0, 33 / 255.0f, 133 / 255.0f), fromSrgb(252 / 255.0f, 210 / 255.0f, 0)},
      {"pure blue + pure yellow", fromSrgb(0, 0, 1), fromSrgb(1, 1, 0)},
      {"red + blue", fromSrgb(1, 0, 0), fromSrgb(0, 0, 1)},
      {"red + white", fromSrgb(1, 0, 0), fromSrgb(1, 1, 1)},
      {"cyan + magenta", fromSrgb(0, 1, 1), fromSrgb(1, 0, 1)},
      {"black + white", fromSrgb(0, 0, 0), fromSrgb(1, 1, 1)},
      {"green + red", fromSrgb(0, 1, 0), fromSrgb(1, 0, 0)}};
  for (const auto& p : pairs)
    fmt::print("mix {:24s} {} + {} -> KM {}  (RGB lerp {})\n", p.name, srgbText(p.a), srgbText(p.b),
               srgbText(model.mix(p.a, p.b, 0.5f)), srgbText(0.5f * (p.a + p.b)));

  const int n = 1 << 20;
  t0 = Clock::now();
  float sink = 0.0f;
  for (int i = 0; i < n; ++i) {
    const float f = float(i) / n;
    sink += model.encode({f, 1.0f - f, std::fmod(f * 7.0f, 1.0f)}).c[1];
  }
  const double encodeNs = secondsSince(t0) / n * 1e9;
  t0 = Clock::now();
  paint::PigmentLatent z = model.encode({0.3f, 0.5f, 0.2f});
  for (int i = 0; i < n; ++i) {
    z.c[0] = float(i) / n;
    sink += model.decode(z).g;
  }
  const double decodeNs = secondsSince(t0) / n * 1e9;
  fmt::print("encode {:.0f} ns/call, decode {:.0f} ns/call (one thread; sink {:.1f})\n", encodeNs, decodeNs, sink);
  return 0;
}
