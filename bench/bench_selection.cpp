/// Benchmark of automatic exemplar-frame selection (paper §6, core/learn/exemplar_selection.h).
///
/// A 120-frame shot with every 6th frame a candidate (20 frames) at 128 × 128: the features are
/// computed first (timed separately, not part of the selection time), once keeping the pixels in
/// the feature mask (the default) and once keeping every pixel (the released code, 327,680
/// samples), then each selection runs with the default EM settings (tolerance 1e-3, at most
/// 100 iterations), a mid EM (1e-4, at most 300) and a tight EM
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
  for (int j = 0; j < d; ++j) data.features.push_back(fmt::format("f{}", j));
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
  for (int f : frames) s += fmt::format("{}{}", s.empty() ? "" : ",", f);
  return s.empty() ? "-" : s;
}

}  // namespace

int main(int argc, char** argv) {
  std::string spec = "builtin:rising-smoke";
  bool synthetic = false;
  int threads = 2, resolution = 128;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--scene" && i + 1 < argc)
      spec = argv[++i];
    else if (a == "--synthetic")
      synthetic = true;
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--resolution" && i + 1 < argc)
      resolution = std::atoi(argv[++i]);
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
    // Two sample sets: the feature mask (Plume's default) and every pixel (the released code).
    struct Dataset {
      std::string name;
      SelectionData data;
      double featureSeconds = 0.0;
    };
    std::vector<Dataset> sets;
    if (synthetic) {
      auto t0 = std::chrono::steady_clock::now();
      sets.push_back({"synthetic", syntheticData(), 0.0});
      sets.back().featureSeconds = seconds(t0);
    } else {
      scene::Scene scene = scene::openScene(spec, ctx);
      for (bool masked : {true, false}) {
        SelectionSettings s = base;
        s.maskedPixelsOnly = masked;
        auto t0 = std::chrono::steady_clock::now();
        SelectionData data = computeSelectionData(scene, s, ctx);
        sets.push_back({masked ? "mask pixels" : "all pixels", std::move(data), seconds(t0)});
      }
    }
    std::printf("exemplar selection: %s at %d px, %d threads\n", spec.c_str(), resolution, threads);
    for (const Dataset& set : sets) {
      std::int64_t n = 0;
      for (const auto& f : set.data.frames) n += f.samples.rows();
      std::printf(
          "  %-12s %zu candidate frames, %d features, %lld samples (|Φ_all|); features %.2f s (not timed "
          "below)\n",
          set.name.c_str(), set.data.frames.size(), int(set.data.features.size()), (long long)n, set.featureSeconds);
    }
    std::printf("\n");

    SelectionSettings mid = base;
    mid.emTolerance = 1e-4;
    mid.emMaxIterations = 300;
    SelectionSettings tight = base;
    tight.emTolerance = 1e-6;
    tight.emMaxIterations = 1000;
    std::printf(
        "| samples | EM | fit s | density s | search s | selection s | EM it mean / max | converged | "
        "exemplars | validation | E per step (runner-up: frame, E gap) "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<std::string> verdicts;
    for (const Dataset& set : sets) {
      SelectionResult results[3];
      double totals[3];
      const SelectionSettings* settings[3] = {&base, &mid, &tight};
      const char* names[3] = {"default (tol 1e-3, ≤100 it)", "mid (tol 1e-4, ≤300 it)", "tight (tol 1e-6, ≤1000 it)"};
      for (int r = 0; r < 3; ++r) {
        auto t = std::chrono::steady_clock::now();
        results[r] = selectExemplars(set.data, *settings[r], ctx);
        totals[r] = seconds(t);
        const SelectionResult& res = results[r];
        double itSum = 0.0;
        int itMax = 0, conv = 0;
        for (const auto& f : res.fits) {
          itSum += f.iterations;
          itMax = std::max(itMax, f.iterations);
          conv += f.converged;
        }
        std::string es;
        for (const auto& st : res.steps) {
          es += fmt::format("{}{:.6g}", es.empty() ? "" : "; ", st.criterion);
          if (st.runnerUp)
            es += fmt::format(" (runner-up {} +{:.3g})", *st.runnerUp, st.runnerUpCriterion - st.criterion);
        }
        std::printf("| %s | %s | %.2f | %.2f | %.3f | %.2f | %.1f / %d | %d/%zu | %s | %s | %s |\n", set.name.c_str(),
                    names[r], res.fitSeconds, res.densitySeconds, res.searchSeconds, totals[r],
                    itSum / double(std::max<std::size_t>(1, res.fits.size())), itMax, conv, res.fits.size(),
                    framesText(res.exemplars).c_str(),
                    res.validationFrame ? std::to_string(*res.validationFrame).c_str() : "-", es.c_str());
        std::fflush(stdout);
      }
      verdicts.push_back(fmt::format(
          "{}: selection {:.2f} s with the default EM (target ≤ 10 s: {}); same exemplars as tight EM: {} (mid EM: "
          "{}); same validation frame: {}",
          set.name, totals[0], totals[0] <= 10.0 ? "met" : "NOT met",
          results[0].exemplars == results[2].exemplars ? "yes" : "NO",
          results[1].exemplars == results[2].exemplars ? "yes" : "no",
          results[0].validationFrame == results[2].validationFrame ? "yes" : "no"));
    }
    std::printf("\n");
    for (const std::string& v : verdicts) std::printf("%s\n", v.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_selection: %s\n", e.what());
    return e.exitCode();
  }
}
