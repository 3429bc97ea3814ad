#include "learn/feature_selection.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include "util/error.h"
#include "util/hash.h"
#include "util/parallel.h"

namespace plume::learn {

namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr int kBlock = 256;

using Scorer = std::function<double(const std::vector<int>&)>;

/// Greedy forward selection (header comment); scores candidates of a round in
/// parallel.
AttributeSelection forwardSelect(const std::vector<std::string>& names, const std::vector<char>& candidate,
                                 const FeatureSelectionSettings& st, const Scorer& score, const RunContext& ctx) {
  const int d = int(names.size());
  AttributeSelection out;
  out.selected = true;
  std::vector<int> chosen;
  double cur = score(chosen);
  out.baselineError = cur;
  std::vector<double> lastRound(d, std::numeric_limits<double>::quiet_NaN());
  const int limit = st.maxFeatures > 0 ? st.maxFeatures : d;
  while (true) {
    std::vector<int> cands;
    for (int k = 0; k < d; ++k)
      if (candidate[k] && std::find(chosen.begin(), chosen.end(), k) == chosen.end()) cands.push_back(k);
    if (cands.empty()) break;
    std::vector<double> scores(cands.size());
    parallelFor(ctx, 0, std::int64_t(cands.size()), [&](std::int64_t c) {
      std::vector<int> s = chosen;
      s.push_back(cands[c]);
      std::sort(s.begin(), s.end());
      scores[c] = score(s);
    });
    for (std::size_t c = 0; c < cands.size(); ++c) lastRound[cands[c]] = scores[c];
    if (int(chosen.size()) >= limit) break;
    std::size_t best = 0;
    for (std::size_t c = 1; c < cands.size(); ++c)
      if (scores[c] < scores[best]) best = c;
    if (!(scores[best] < cur * (1.0 - st.relativeMargin)) || !(cur - scores[best] > 1e-12 * std::max(1.0, cur))) break;
    chosen.push_back(cands[best]);
    std::sort(chosen.begin(), chosen.end());
    cur = scores[best];
    for (int k : chosen) lastRound[k] = std::numeric_limits<double>::quiet_NaN();
  }
  out.error = cur;
  // Removal importance of the chosen features.
  std::vector<double> removal(chosen.size());
  parallelFor(ctx, 0, std::int64_t(chosen.size()), [&](std::int64_t c) {
    std::vector<int> s;
    for (int k : chosen)
      if (k != chosen[c]) s.push_back(k);
    removal[c] = score(s) - cur;
  });
  // Report in selection order: re-derive it from the rounds is not needed;
  // stack order is used.
  for (int k : chosen) out.chosen.push_back(names[k]);
  for (int k = 0; k < d; ++k) {
    FeatureImportance fi;
    fi.name = names[k];
    fi.candidate = candidate[k] != 0;
    auto it = std::find(chosen.begin(), chosen.end(), k);
    fi.chosen = it != chosen.end();
    if (fi.chosen)
      fi.importance = removal[it - chosen.begin()];
    else if (fi.candidate && std::isfinite(lastRound[k]))
      fi.importance = cur - lastRound[k];
    out.importance.push_back(fi);
  }
  return out;
}

AttributeSelection allFeatures(const std::vector<std::string>& names, std::string note) {
  AttributeSelection out;
  out.chosen = names;
  out.note = std::move(note);
  for (const auto& n : names) out.importance.push_back({n, true, true, 0.0});
  return out;
}

}  // namespace

void FeatureSelectionSettings::validate() const {
  if (blockSize < 1)
    throw InputError(fmt::format("selection block_size = {} must be ≥ 1", blockSize), {.key = "block_size"});
  if (!(relativeMargin >= 0.0) || !std::isfinite(relativeMargin))
    throw InputError(fmt::format("selection relative_margin = {} must be ≥ 0", relativeMargin),
                     {.key = "relative_margin"});
  if (maxFeatures < 0)
    throw InputError(fmt::format("selection max_features = {} must be ≥ 0", maxFeatures), {.key = "max_features"});
  if (colorTrainSamples < 16)
    throw InputError(fmt::format("selection color_train_samples = {} must be ≥ 16", colorTrainSamples),
                     {.key = "color_train_samples"});
  if (colorQueries < 16)
    throw InputError(fmt::format("selection color_queries = {} must be ≥ 16", colorQueries), {.key = "color_queries"});
}

std::array<RegressionSums, kFolds> accumulateScalarSums(const std::vector<const TrainingFrame*>& frames, int blockSize,
                                                        const RunContext& ctx) {
  if (frames.empty()) throw InputError("width/length model: no exemplar frames");
  const int d = frames.front()->features.dims();
  const int c = d + 3;  // x, 1, width, length
  struct Task {
    int frame, y0, y1;
  };
  std::vector<Task> tasks;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    if (frames[fi]->features.dims() != d || frames[fi]->features.featureNames != frames.front()->features.featureNames)
      throw InputError("exemplars disagree on their features", {.frame = frames[fi]->frame});
    if (frames[fi]->targets.width != frames[fi]->features.width ||
        frames[fi]->targets.height != frames[fi]->features.height)
      throw InputError("exemplar targets and features differ in size", {.frame = frames[fi]->frame});
    for (int y = 0; y < frames[fi]->features.height; y += blockSize)
      tasks.push_back({int(fi), y, std::min(y + blockSize, frames[fi]->features.height)});
  }
  std::vector<std::array<Eigen::MatrixXd, kFolds>> partial(tasks.size());
  parallelFor(ctx, 0, std::int64_t(tasks.size()), [&](std::int64_t ti) {
    const Task& t = tasks[ti];
    const FeatureStack& fs = frames[t.frame]->features;
    const ExemplarTargets& tg = frames[t.frame]->targets;
    std::array<RowMat, kFolds> X;
    std::array<int, kFolds> count{};
    for (int f = 0; f < kFolds; ++f) {
      X[f].resize(kBlock, c);
      partial[ti][f] = Eigen::MatrixXd::Zero(c, c);
    }
    auto flush = [&](int f) {
      if (!count[f]) return;
      partial[ti][f].noalias() += X[f].topRows(count[f]).transpose() * X[f].topRows(count[f]);
      count[f] = 0;
    };
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = 0; x < fs.width; ++x) {
        const int i = y * fs.width + x;
        const int f = spatialFold(x, y, blockSize);
        double* row = X[f].row(count[f]).data();
        const float* v = fs.pixel(i);
        for (int k = 0; k < d; ++k) row[k] = v[k];
        row[d] = 1.0;
        row[d + 1] = tg.strokeWidth[i];
        row[d + 2] = tg.strokeLength[i];
        if (++count[f] == kBlock) flush(f);
      }
    for (int f = 0; f < kFolds; ++f) flush(f);
  });
  std::array<RegressionSums, kFolds> out;
  for (int f = 0; f < kFolds; ++f) {
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(c, c);
    for (const auto& p : partial) g += p[f];
    RegressionSums s(d, 2);
    s.n = g(d, d);
    s.sx = g.block(0, d, d, 1);
    s.sy = g.block(d + 1, d, 2, 1);
    s.sxx = g.topLeftCorner(d, d);
    s.sxy = g.block(0, d + 1, d, 2);
    s.syy = g.bottomRightCorner(2, 2).diagonal();
    out[f] = s;
  }
  return out;
}

FeatureSelection selectFeatures(const std::vector<const TrainingFrame*>& frames,
                                const std::array<RegressionSums, kFolds>& scalar,
                                const FoldedOrientationSums& orientation, const ColorModelSettings& color,
                                const FeatureSelectionSettings& st, const RunContext& ctx) {
  st.validate();
  color.validate();
  PLUME_CHECK(!frames.empty());
  const std::vector<std::string>& names = frames.front()->features.featureNames;
  const int d = int(names.size());
  FeatureSelection out;
  if (!st.enabled) {
    out.color = out.width = out.length = out.orientation = allFeatures(names, "selection off");
    return out;
  }
  // Candidates: features that vary over the training pixels.
  RegressionSums total = scalar[0];
  for (int f = 1; f < kFolds; ++f) total += scalar[f];
  std::vector<char> candidate(d, 0);
  for (int k = 0; k < d && total.n > 0; ++k) {
    const double mean = total.sx[k] / total.n;
    const double var = total.sxx(k, k) / total.n - mean * mean;
    candidate[k] = var > 1e-10 * std::max(1.0, mean * mean);
  }
  bool foldsFilled = true;
  for (int f = 0; f < kFolds; ++f) foldsFilled = foldsFilled && scalar[f].n >= 1.0;

  // --- width and length ---
  std::array<RegressionSums, kFolds> train;
  for (int f = 0; f < kFolds; ++f) {
    train[f] = total;
    train[f] -= scalar[f];
  }
  auto scalarScorer = [&](int target) -> Scorer {
    return [&, target](const std::vector<int>& s) {
      double sse = 0.0;
      for (int f = 0; f < kFolds; ++f) {
        const LinearScalarModel m = fitBayesianRidge(train[f].select(s), target);
        sse += sumsMeanSquaredError(m, scalar[f].select(s), target) * scalar[f].n;
      }
      return sse / total.n;
    };
  };
  if (foldsFilled) {
    out.width = forwardSelect(names, candidate, st, scalarScorer(0), ctx);
    out.length = forwardSelect(names, candidate, st, scalarScorer(1), ctx);
  } else {
    out.width = out.length = allFeatures(names, "too few pixels for spatial folds");
  }

  // --- orientation ---
  bool orientFilled = true;
  for (int f = 0; f < kFolds; ++f) orientFilled = orientFilled && orientation.folds[f].n >= 1.0;
  if (orientFilled) {
    const OrientationSums all = orientation.total();
    std::array<OrientationSums, kFolds> otrain;
    for (int f = 0; f < kFolds; ++f) {
      otrain[f] = all;
      otrain[f] -= orientation.folds[f];
    }
    Scorer score = [&](const std::vector<int>& s) {
      std::vector<int> w = {0};
      for (int k : s) w.push_back(k + 1);
      double err = 0.0;
      for (int f = 0; f < kFolds; ++f) {
        Eigen::MatrixXd a, af;
        Eigen::VectorXd b, bf;
        otrain[f].assemble(w, a, b);
        orientation.folds[f].assemble(w, af, bf);
        const double ridge = 1e-9 * std::max(a.trace() / double(a.rows()), 1e-300);
        Eigen::MatrixXd ar = a;
        ar.diagonal().array() += ridge;
        Eigen::LLT<Eigen::MatrixXd> llt(ar);
        const Eigen::VectorXd th =
            llt.info() == Eigen::Success ? Eigen::VectorXd(llt.solve(b)) : solveMinimumNorm(a, b);
        err += std::max(th.dot(af * th) - 2.0 * th.dot(bf) + orientation.folds[f].yy, 0.0);
      }
      return err / all.n;
    };
    out.orientation = forwardSelect(names, candidate, st, score, ctx);
  } else {
    out.orientation = allFeatures(names, "too few orientation training pixels for spatial folds");
  }

  // --- colour ---
  // Seeded subsample of training and held-out pixels per fold (pixel id = frame
  // << 32 | index).
  std::array<std::vector<std::uint64_t>, kFolds> inFold;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const FeatureStack& fs = frames[fi]->features;
    for (int y = 0; y < fs.height; ++y)
      for (int x = 0; x < fs.width; ++x)
        inFold[spatialFold(x, y, st.blockSize)].push_back((std::uint64_t(fi) << 32) | std::uint64_t(y * fs.width + x));
  }
  auto sample = [&](std::vector<std::uint64_t> pool, int m, std::uint64_t stream) {
    if (int(pool.size()) > m) {
      Rng rng(hashValues({ctx.seed, 0x5E1EC7ull, stream}));
      for (int i = 0; i < m; ++i) {
        const std::size_t j = i + std::size_t(rng.uniform() * double(pool.size() - i));
        std::swap(pool[i], pool[std::min(j, pool.size() - 1)]);
      }
      pool.resize(m);
      std::sort(pool.begin(), pool.end());
    }
    return pool;
  };
  bool colorFilled = true;
  for (int f = 0; f < kFolds; ++f) colorFilled = colorFilled && !inFold[f].empty();
  if (!colorFilled) {
    out.color = allFeatures(names, "too few pixels for spatial folds");
    return out;
  }
  std::array<std::vector<std::uint64_t>, kFolds> trainIds, queryIds;
  for (int f = 0; f < kFolds; ++f) {
    std::vector<std::uint64_t> pool;
    for (int g = 0; g < kFolds; ++g)
      if (g != f) pool.insert(pool.end(), inFold[g].begin(), inFold[g].end());
    trainIds[f] = sample(std::move(pool), st.colorTrainSamples, 2 * f);
    queryIds[f] = sample(inFold[f], st.colorQueries, 2 * f + 1);
  }
  auto featureAt = [&](std::uint64_t id) { return frames[id >> 32]->features.pixel(std::int64_t(id & 0xFFFFFFFFu)); };
  auto rgbaAt = [&](std::uint64_t id) {
    return frames[id >> 32]->targets.rgba.data() + 4 * std::size_t(id & 0xFFFFFFFFu);
  };
  std::array<std::vector<double>, kFolds> queryLab;
  for (int f = 0; f < kFolds; ++f) {
    queryLab[f].resize(queryIds[f].size() * 3);
    for (std::size_t q = 0; q < queryIds[f].size(); ++q) srgbToLab(rgbaAt(queryIds[f][q]), &queryLab[f][3 * q]);
  }
  std::size_t totalQueries = 0;
  for (int f = 0; f < kFolds; ++f) totalQueries += queryIds[f].size();
  Scorer colorScore = [&](const std::vector<int>& s) {
    const int p = int(s.size());
    double err = 0.0;
    for (int f = 0; f < kFolds; ++f) {
      const auto& tid = trainIds[f];
      std::vector<float> pts(tid.size() * p);
      for (std::size_t i = 0; i < tid.size(); ++i) {
        const float* v = featureAt(tid[i]);
        for (int c = 0; c < p; ++c) pts[i * p + c] = v[s[c]];
      }
      KdTree tree;
      tree.build(pts, int(tid.size()), p);
      float mean[4] = {0, 0, 0, 0};
      if (p == 0) {
        double acc[4] = {0, 0, 0, 0};
        for (auto id : tid)
          for (int c = 0; c < 4; ++c) acc[c] += rgbaAt(id)[c];
        for (int c = 0; c < 4; ++c) mean[c] = float(acc[c] / double(tid.size()));
      }
      std::vector<float> q(p);
      int idx[64];
      float dist[64];
      for (std::size_t qi = 0; qi < queryIds[f].size(); ++qi) {
        const float* v = featureAt(queryIds[f][qi]);
        for (int c = 0; c < p; ++c) q[c] = v[s[c]];
        float pred[4] = {mean[0], mean[1], mean[2], mean[3]};
        if (p > 0) {
          const int found =
              tree.query(q.data(), color.k, color.search == KnnSearch::Exact ? 0 : color.maxLeaves, idx, dist);
          for (int c = 0; c < 4; ++c) pred[c] = 0.0f;
          for (int i = 0; i < found; ++i)
            for (int c = 0; c < 4; ++c) pred[c] += rgbaAt(tid[idx[i]])[c] / float(found);
        }
        double lab[3];
        srgbToLab(pred, lab);
        const double* t = &queryLab[f][3 * qi];
        err += std::sqrt((lab[0] - t[0]) * (lab[0] - t[0]) + (lab[1] - t[1]) * (lab[1] - t[1]) +
                         (lab[2] - t[2]) * (lab[2] - t[2])) +
               100.0 * std::abs(pred[3] - rgbaAt(queryIds[f][qi])[3]);
      }
    }
    return err / double(totalQueries);
  };
  out.color = forwardSelect(names, candidate, st, colorScore, ctx);
  return out;
}

}  // namespace plume::learn
