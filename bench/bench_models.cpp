// Learning models (paper §7; spec learning.md §3): training time with 1–4 exemplars at 512²
// (feature selection included), preview retraining at 256² reusing the selection, transfer per
// 512² frame, and approximate vs exact colour search (ΔE and time). Synthetic but realistic
// stacks: d = 15 smooth feature fields with pixel noise, 10 unit basis fields; targets depend on
// a few features (posterised colour, linear width/length, feature-weighted bases). Also: transfer
// of a frame with a flat background (repeated queries), and the orientation smoothing's cost.
//
// Usage: bench_models [threads (default 2)]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "../tests/core/models/model_test_data.h"
#include "learn/color_model.h"
#include "learn/orientation_smoothing.h"
#include "learn/style.h"
#include "learn/transfer.h"
#include "util/parallel.h"

using namespace plume;
using namespace plume::learn;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

test::TargetFunctions benchTargets() {
  test::TargetFunctions fn;
  fn.color = [](const float* f, float* rgba) { test::posterizedColor(f, 15, rgba); };
  fn.width = [](const float* f) { return 0.03f + 0.01f * f[0] + 0.004f * f[14]; };
  fn.length = [](const float* f) { return 0.06f + 0.02f * f[13] - 0.01f * f[3]; };
  fn.orientation = [](const float* f, const float* b, float* dir) {
    const float a1 = 1.0f + 0.5f * f[0], a3 = 0.6f * f[14], a8 = 0.3f;
    dir[0] = a1 * b[2] + a3 * b[6] + a8 * b[16];
    dir[1] = a1 * b[3] + a3 * b[7] + a8 * b[17];
  };
  fn.label = [](const float* f) { return f[0] > 0.2f ? 2 : (f[13] > 0.0f ? 1 : 0); };
  return fn;
}

TrainingFrame benchFrame(int size, double time, int frame) {
  TrainingFrame f;
  f.frame = frame;
  f.features = test::syntheticStack(size, size, 15, 10, time, 2025, 0.01f);
  f.targets = test::makeSyntheticTargets(f.features, benchTargets());
  f.targets.alpha.resize(f.features.pixels());
  for (int i = 0; i < f.features.pixels(); ++i) f.targets.alpha[i] = f.features.pixel(i)[12] < 0.4f ? 1.0f : 0.0f;
  return f;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s.empty() ? "-" : s;
}

}  // namespace

int main(int argc, char** argv) {
  RunContext ctx;
  ctx.threads = argc > 1 ? std::atoi(argv[1]) : 2;
  ctx.seed = 1;
  fmt::print("bench_models: {} threads, 512² frames, d = 15, 10 bases\n\n", ctx.threads);
  std::vector<TrainingFrame> frames;
  for (int e = 0; e < 4; ++e) frames.push_back(benchFrame(512, 1.3 * e, 20 + 30 * e));
  const FeatureStack query = benchFrame(512, 0.65, 35).features;
  const ExemplarTargets queryTruth = benchFrame(512, 0.65, 35).targets;

  struct Row {
    std::string what, target;
    double value;
    std::string unit;
  };
  std::vector<Row> rows;
  Style last;
  StyleTimings tm;
  fmt::print("training (selection on):\n  {:>3} {:>8} {:>8} {:>8} {:>8} {:>8}\n", "E", "sums", "select", "fits",
             "colour", "total");
  for (int e = 1; e <= 4; ++e) {
    std::vector<TrainingFrame> sub(frames.begin(), frames.begin() + e);
    last = trainStyle(sub, {}, {}, ctx, nullptr, &tm);
    fmt::print("  {:>3} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f}\n", e, tm.sums, tm.selection, tm.fits, tm.color,
               tm.total);
    rows.push_back({fmt::format("train {} exemplar(s) 512²", e), "≤ 5 s", tm.total, "s"});
  }
  const FeatureSelection& sel = last.selection;
  fmt::print("\nselection (4 exemplars): chosen features and held-out error (baseline → chosen)\n");
  for (auto [name, a] : {std::pair{"colour", &sel.color}, std::pair{"width", &sel.width},
                         std::pair{"length", &sel.length}, std::pair{"orientation", &sel.orientation}}) {
    fmt::print("  {:<12} {:<60} {:.4g} → {:.4g}\n", name, join(a->chosen), a->baselineError, a->error);
    std::string imp;
    for (const auto& f : a->importance)
      if (f.chosen) imp += fmt::format(" {}={:.3g}", f.name, f.importance);
    fmt::print("  {:<12} importance (error increase when removed):{}\n", "", imp);
  }
  fmt::print(
      "  truth: colour f0,f13 (intensity_l, mean_free_path); width f0,f14; length f13,f3; "
      "orientation f0,f14 (+constant)\n");

  // Preview retraining at 256², reusing the selection.
  std::vector<TrainingFrame> small;
  for (int e = 0; e < 4; ++e) small.push_back(benchFrame(256, 1.3 * e, 20 + 30 * e));
  double best = 1e9;
  for (int rep = 0; rep < 3; ++rep) {
    trainStyle(small, {}, {}, ctx, &sel, &tm);
    best = std::min(best, tm.total);
  }
  rows.push_back({"preview retrain 4 × 256² (reused selection)", "≤ 0.5 s", best, "s"});

  // Transfer per 512² frame.
  auto timeTransfer = [&](const Style& s) {
    double b = 1e9;
    TransferredFields t;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = Clock::now();
      t = transferFrame(s, query, ctx);
      b = std::min(b, since(t0));
    }
    double de = 0.0, wErr = 0.0;
    for (int i = 0; i < query.pixels(); ++i) {
      de += deltaE(&t.color[4 * i], &queryTruth.rgba[4 * i]);
      wErr += std::abs(t.strokeWidth[i] - queryTruth.strokeWidth[i]);
    }
    fmt::print("  transfer: mean ΔE vs truth {:.3f}, mean |Δwidth| {:.2e}\n", de / query.pixels(),
               wErr / query.pixels());
    return b;
  };
  fmt::print("\ntransfer, style of 4 exemplars, selected features, approximate colour search:\n");
  rows.push_back({"transfer 512² (selected features, approx.)", "≤ 0.3 s", timeTransfer(last), "s"});
  StyleSettings off;
  off.selection.enabled = false;
  Style allStyle = trainStyle(frames, off, {}, ctx, nullptr, &tm);
  rows.push_back({"train 4 exemplars, selection off", "-", tm.total, "s"});
  fmt::print("transfer, style of 4 exemplars, all 15 features (paper code), approximate colour search:\n");
  rows.push_back({"transfer 512² (all features, approx.)", "≤ 0.3 s", timeTransfer(allStyle), "s"});

  // Approximate vs exact colour search.
  fmt::print("\ncolour search, approximate vs exact 3-NN on the 262144 pixels of a held-out frame:\n");
  fmt::print("  {:<22} {:>6} {:>10} {:>12} {:>12}\n", "model", "leaves", "time (s)", "ΔE vs exact", "ΔE vs truth");
  for (const Style* s : {&last, &allStyle}) {
    ColorModel m = s->color;
    std::vector<int> cols;
    for (const auto& f : m.features) cols.push_back(query.featureIndex(f));
    const int p = int(cols.size()), n = query.pixels();
    auto run = [&](KnnSearch search, int leaves, std::vector<float>& out) {
      m.search = search;
      m.maxLeaves = leaves;
      out.resize(std::size_t(n) * 4);
      const auto t0 = Clock::now();
      parallelFor(
          ctx, 0, query.height,
          [&](std::int64_t y) {
            std::vector<float> q(p + 1);
            ColorModel::Chain chain;
            for (int x = 0; x < query.width; ++x) {
              const std::size_t i = std::size_t(y) * query.width + x;
              for (int c = 0; c < p; ++c) q[c] = query.pixel(std::int64_t(i))[cols[c]];
              m.predict(q.data(), &out[4 * i], nullptr, &chain);
            }
          },
          8);
      return since(t0);
    };
    std::vector<float> exact, approx;
    const double te = run(KnnSearch::Exact, 0, exact);
    auto meanDe = [&](const std::vector<float>& a, const std::vector<float>& b) {
      double s = 0;
      for (int i = 0; i < n; ++i) s += deltaE(&a[4 * i], &b[4 * i]);
      return s / n;
    };
    const std::string label = fmt::format("{} features ({} pts)", p, m.size());
    fmt::print("  {:<22} {:>6} {:>10.3f} {:>12.3f} {:>12.3f}\n", label, "exact", te, 0.0,
               meanDe(exact, queryTruth.rgba));
    for (int leaves : {1, 4, 8, 16, 24, 48}) {
      const double ta = run(KnnSearch::Approximate, leaves, approx);
      fmt::print("  {:<22} {:>6} {:>10.3f} {:>12.3f} {:>12.3f}\n", label, leaves, ta, meanDe(approx, exact),
                 meanDe(approx, queryTruth.rgba));
      if (leaves == ColorModelSettings().maxLeaves) {
        rows.push_back(
            {fmt::format("colour approx. ΔE vs exact, {} features", p), "≤ 1.0", meanDe(approx, exact), "ΔE"});
        rows.push_back({fmt::format("colour approx. search 512², {} features", p), "-", ta, "s"});
        rows.push_back({fmt::format("colour exact search 512², {} features", p), "-", te, "s"});
      }
    }
  }

  // Real frames have a flat background: outside the medium every feature is constant, so
  // consecutive queries repeat and reuse the previous neighbours (ColorModel::Chain).
  {
    FeatureStack flat = query;
    const int d = flat.dims();
    int background = 0;
    for (int i = 0; i < flat.pixels(); ++i)
      if (query.pixel(i)[12] > 0.3f) {
        for (int k = 0; k < d; ++k) flat.values[std::size_t(i) * d + k] = query.pixel(0)[k];
        ++background;
      }
    double b = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = Clock::now();
      transferFrame(allStyle, flat, ctx);
      b = std::min(b, since(t0));
    }
    fmt::print("\ntransfer, all 15 features, frame with a flat background ({:.0f}% of the pixels): {:.3f} s\n",
               100.0 * background / flat.pixels(), b);
    rows.push_back({"transfer 512² (all features, flat background)", "≤ 0.3 s", b, "s"});
  }

  // Orientation smoothing over ±w native frames (learn/orientation_smoothing.h): the cost of a
  // neighbour's orientation-only transfer and of the smoothing per output frame, in a 30-frame
  // run (each native frame pulled once, spectra kept in the ring).
  {
    const OrientationSmoother smoother(query.width, query.height, 24.0, {});
    double rawSeconds = 0.0;
    OrientationStream stream(smoother, 1, 30, [&](int) {
      const auto t0 = Clock::now();
      TransferredFields t = transferOrientation(allStyle, query, ctx);
      rawSeconds += since(t0);
      return OrientationFrame{std::move(t.orientationX), std::move(t.orientationY)};
    });
    const auto t0 = Clock::now();
    for (int f = 1; f <= 30; ++f) stream.next(f, ctx);
    const double total = since(t0);
    fmt::print(
        "\norientation smoothing, 30 frames at 512², w = {}: orientation-only transfer {:.3f} s/frame, "
        "smoothing (DCTs + window sums) {:.3f} s/frame\n",
        smoother.radius(), rawSeconds / 30.0, (total - rawSeconds) / 30.0);
    rows.push_back({"orientation-only transfer 512² (a neighbour)", "-", rawSeconds / 30.0, "s"});
    rows.push_back({"orientation smoothing 512² per output frame", "-", (total - rawSeconds) / 30.0, "s"});
  }

  fmt::print("\n{:<48} {:>10} {:>12}\n", "measurement", "target", "measured");
  for (const auto& r : rows) fmt::print("{:<48} {:>10} {:>10.3f} {}\n", r.what, r.target, r.value, r.unit);
  return 0;
}
