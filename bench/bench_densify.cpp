// Densification of stroke annotations (spec learning.md §2.2–2.4): the live loop retrains on
// every stroke edit and densifies the exemplar's strokes again, so this is on the edit → preview
// path. Times densifyAnnotations at 512² (half-resolution evaluation, as the default, and every
// pixel) for the bundled example's strokes and for synthetic sets of 10–120 strokes, and prints
// how many RBF centres each has.
//
// Usage: bench_densify [threads (default 2)] [project folder (default
// resources/examples/rising-smoke, skipped when absent)]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "learn/densify.h"
#include "project/project.h"
#include "util/hash.h"
#include "util/parallel.h"

using namespace plume;
using namespace plume::learn;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Curved strokes of 8 vertices each, spread over the image (seeded).
std::vector<StrokeAnnotation> syntheticStrokes(int count) {
  Rng rng(hashValues({std::uint64_t(count), 7u}));
  auto uniform = [&] { return double(rng.nextU64() >> 11) / double(1ull << 53); };
  std::vector<StrokeAnnotation> out(static_cast<std::size_t>(count));
  for (auto& s : out) {
    const glm::dvec2 start(0.1 + 0.8 * uniform(), 0.1 + 0.8 * uniform());
    const double angle = 6.2832 * uniform(), bend = 0.6 * (uniform() - 0.5);
    for (int i = 0; i < 8; ++i) {
      const double a = angle + bend * i;
      s.points.push_back(start + 0.012 * double(i) * glm::dvec2(std::cos(a), std::sin(a)));
    }
    s.width = 0.01 + 0.02 * uniform();
  }
  return out;
}

void row(const std::string& name, const std::vector<StrokeAnnotation>& strokes, const RunContext& ctx) {
  double best[2] = {1e30, 1e30};
  int centres = 0;
  for (int half = 0; half < 2; ++half)
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = Clock::now();
      const DenseAnnotation d = densifyAnnotations(strokes, 512, 512, {.halfResolution = half == 0}, ctx);
      best[half] = std::min(best[half], since(t0));
      centres = d.centres;
    }
  fmt::print("| {} | {} | {} | {:.3f} s | {:.3f} s |\n", name, strokes.size(), centres, best[0], best[1]);
}

}  // namespace

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 2;
  const std::filesystem::path project = argc > 2 ? argv[2] : "resources/examples/rising-smoke";
  RunContext ctx;
  ctx.threads = threads;
  fmt::print("densifyAnnotations at 512², {} thread(s), best of 3\n\n", threads);
  fmt::print("| strokes | count | RBF centres | half resolution (default) | every pixel |\n|---|---|---|---|---|\n");
  if (std::filesystem::exists(project / "project.json")) {
    const project::Project p = project::loadProject(project);
    for (const auto& e : p.exemplars)
      if (!e.strokes.empty()) row(fmt::format("{} frame {}", project.filename().string(), e.frame), e.strokes, ctx);
  } else {
    fmt::print("({} absent: the bundled example's row is skipped)\n", project.string());
  }
  for (int n : {10, 40, 80, 120}) row("synthetic", syntheticStrokes(n), ctx);
  return 0;
}
