/// Benchmark of automatic exemplar-frame selection (paper §6, core/learn/exemplar_selection.h).
///
/// A 120-frame shot with every 6th frame a candidate (20 frames) at 128 × 128: the features are
/// computed first (timed separately, not part of the selection time), then the selection runs
/// with the default EM settings (tolerance 1e-3, at most 100 iterations) and with a tight EM
/// (tolerance 1e-6, at most 1000 iterations). The table gives the time of each phase (GMM fits,
/// ln q_f over Φ_all, greedy search), the EM iterations, the chosen frames, and whether the
/// default run selects the same frames as the tight one. Target: ≤ 10 s on 2 cores.
///
/// Usage: bench_selection [--scene SPEC] [--synthetic] [--threads N] [--resolution N]
///        (defaults builtin:rising-smoke, 2 threads, 128; --synthetic replaces the scene by
///        20 frames of 16384 15-d samples built in code, three drifting regimes).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "learn/exemplar_selection.h"
#include "learn/selection_features.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/hash.h"

using namespace plume;
using namespace plume::learn;

namespace {

double seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double gaussian(Rng& rng) {
  double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// 20 frames of 16384 samples in 15 dimensions: three regimes whose clusters drift over time.
SelectionData syntheticData() {
  SelectionData data;
  const int d = 15, n = 16384;
  for (int j = 0; j < d; ++j) data.features.push_back("f" + std::to_string(j));
  for (int i = 0; i < 20; ++i) {
    SelectionFrame f;
    f.frame = 6 * (i + 1);
    f.samples.resize(n, d);
    Rng rng(hashValues({17, std::uint64_t(i)}));
    const int regime = i * 3 / 20;
    for (int s = 0; s < n; ++s) {
      int cluster = int(rng.uniform() * 6.0);
      for (int j = 0; j < d; ++j) {
        double centre = 0.3 * std::sin(1.7 * cluster + 0.9 * j + 2.1 * regime) + 0.02 * i * (j % 3);
        f.samples(s, j) = float(centre + (0.05 + 0.02 * cluster) * gaussian(rng));
      }
    }
    data.frames.push_back(std::move(f));
  }
  return data;
}

std::string framesText(const std::vector<int>& frames) {
  std::string s;
  for (int f : frames) s += (s.empty() ? "" : ",") + std::to_string(f);
  return s.empty() ? "-" : s;
}

}  // namespace

int main(int argc, char** argv) {
  std::string spec = "builtin:rising-smoke";
  bool synthetic = false;
  int threads = 2, resolution = 128;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--scene" && i + 1 < argc) spec = argv[++i];
    else if (a == "--synthetic") synthetic = true;
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (a == "--resolution" && i + 1 < argc) resolution = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_selection [--scene SPEC] [--synthetic] [--threads N] [--resolution N]\n");
      return 2;
    }
  }
  try {
    RunContext ctx;
    ctx.threads = threads;
    SelectionSettings base;
    base.resolution = resolution;
    SelectionData data;
    double featureSeconds = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    if (synthetic) {
      data = syntheticData();
      spec = "synthetic";
    } else {
      scene::Scene scene = scene::openScene(spec, ctx);
      data = computeSelectionData(scene, base, ctx);
    }
    featureSeconds = seconds(t0);
    std::int64_t n = 0;
    for (const auto& f : data.frames) n += f.samples.rows();
    std::printf("exemplar selection: %s, %zu candidate frames, %d features, %lld samples (|Φ_all|), %d threads\n",
                spec.c_str(), data.frames.size(), int(data.features.size()), (long long)n, threads);
    std::printf("feature computation (not part of the selection time): %.2f s\n\n", featureSeconds);

    struct Row {
      const char* name;
      SelectionSettings settings;
      SelectionResult result;
      double total = 0.0;
    };
    std::vector<Row> rows;
    rows.push_back({"default EM (tol 1e-3, ≤100 it)", base, {}, 0.0});
    SelectionSettings tight = base;
    tight.emTolerance = 1e-6;
    tight.emMaxIterations = 1000;
    rows.push_back({"tight EM (tol 1e-6, ≤1000 it)", tight, {}, 0.0});
    for (Row& r : rows) {
      auto t = std::chrono::steady_clock::now();
      r.result = selectExemplars(data, r.settings, ctx);
      r.total = seconds(t);
    }
    std::printf("| run | fit s | density s | search s | total s | EM it mean / max | converged | exemplars | "
                "validation | E per step |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
      double itSum = 0.0;
      int itMax = 0, conv = 0;
      for (const auto& f : r.result.fits) {
        itSum += f.iterations;
        itMax = std::max(itMax, f.iterations);
        conv += f.converged;
      }
      std::string es;
      for (const auto& s : r.result.steps) es += (es.empty() ? "" : " ") + fmt::format("{:.6g}", s.criterion);
      std::printf("| %s | %.2f | %.2f | %.3f | %.2f | %.1f / %d | %d/%zu | %s | %s | %s |\n", r.name,
                  r.result.fitSeconds, r.result.densitySeconds, r.result.searchSeconds, r.total,
                  itSum / std::max<std::size_t>(1, r.result.fits.size()), itMax, conv, r.result.fits.size(),
                  framesText(r.result.exemplars).c_str(),
                  r.result.validationFrame ? std::to_string(*r.result.validationFrame).c_str() : "-", es.c_str());
    }
    bool same = rows[0].result.exemplars == rows[1].result.exemplars;
    bool sameValidation = rows[0].result.validationFrame == rows[1].result.validationFrame;
    std::printf("\nselection time (default EM): %.2f s (target ≤ 10 s on 2 cores: %s)\n", rows[0].total,
                rows[0].total <= 10.0 ? "met" : "NOT met");
    std::printf("same exemplars as the tight-EM run: %s; same validation frame: %s\n", same ? "yes" : "NO",
                sameValidation ? "yes" : "no");
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_selection: %s\n", e.what());
    return e.exitCode();
  }
}
