#include "learn/exemplar_selection.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "learn/training_data.h"
#include "util/error.h"
#include "util/parallel.h"

namespace plume::learn {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

double logAddExp(double a, double b) {
  if (a == kNegInf) return b;
  if (b == kNegInf) return a;
  double hi = std::max(a, b);
  return hi + std::log1p(std::exp(-std::abs(a - b)));
}

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double lambdaMax(int components, int dims) {
  return 0.5 * (components - 1) * dims * (dims + 3.0);
}

double paramsPerFrame(int components, int dims) {
  return components * (1.0 + dims + dims * (dims + 1) / 2.0);
}

[[noreturn]] void badSetting(const char* member, const std::string& why) {
  throw InputError(fmt::format("SelectionSettings.{} {}", member, why), {.key = member});
}

}  // namespace

std::vector<std::string> defaultSelectionFeatures() {
  return canonicalFeatureOrder();
}

void SelectionSettings::validate() const {
  if (features.empty()) badSetting("features", "is empty");
  std::set<std::string> seen;
  for (const std::string& f : features)
    if (!seen.insert(f).second) badSetting("features", fmt::format("lists '{}' twice", f));
  if (resolution < 8 || resolution > 4096) badSetting("resolution", fmt::format("= {} is outside 8..4096", resolution));
  if (featureQuality != "draft" && featureQuality != "standard" && featureQuality != "reference")
    badSetting("featureQuality", fmt::format("= '{}' is not draft, standard or reference", featureQuality));
  if (frameStep < 1 || frameStep > 1000) badSetting("frameStep", fmt::format("= {} is outside 1..1000", frameStep));
  if (components < 1 || components > 256) badSetting("components", fmt::format("= {} is outside 1..256", components));
  if (!(lambdaDivisor > 0.0) || !std::isfinite(lambdaDivisor))
    badSetting("lambdaDivisor", fmt::format("= {} must be finite and > 0", lambdaDivisor));
  if (maxExemplars < 1 || maxExemplars > 64)
    badSetting("maxExemplars", fmt::format("= {} is outside 1..64", maxExemplars));
  if (!(densityFloor >= 0.0) || !std::isfinite(densityFloor))
    badSetting("densityFloor", fmt::format("= {} must be finite and ≥ 0", densityFloor));
  if (emMaxIterations < 1 || emMaxIterations > 100000)
    badSetting("emMaxIterations", fmt::format("= {} is outside 1..100000", emMaxIterations));
  if (!(emTolerance >= 0.0) || !std::isfinite(emTolerance))
    badSetting("emTolerance", fmt::format("= {} must be finite and ≥ 0", emTolerance));
  if (!(emRegularization >= 0.0) || !std::isfinite(emRegularization))
    badSetting("emRegularization", fmt::format("= {} must be finite and ≥ 0", emRegularization));
}

GmmSettings SelectionSettings::gmmSettings() const {
  GmmSettings g;
  g.components = components;
  g.maxIterations = emMaxIterations;
  g.tolerance = emTolerance;
  g.regularization = emRegularization;
  return g;
}

void to_json(nlohmann::json& j, const SelectionSettings& s) {
  j = {{"features", s.features},
       {"resolution", s.resolution},
       {"featureQuality", s.featureQuality},
       {"frameStep", s.frameStep},
       {"maskedPixelsOnly", s.maskedPixelsOnly},
       {"components", s.components},
       {"lambdaDivisor", s.lambdaDivisor},
       {"maxExemplars", s.maxExemplars},
       {"densityFloor", s.densityFloor},
       {"allowRepeats", s.allowRepeats},
       {"emMaxIterations", s.emMaxIterations},
       {"emTolerance", s.emTolerance},
       {"emRegularization", s.emRegularization}};
}

void from_json(const nlohmann::json& j, SelectionSettings& s) {
  if (!j.is_object()) throw InputError("selection settings must be a JSON object", {.key = "/"});
  auto get = [&](const std::string& key, auto& member) {
    try {
      member = j.at(key).get<std::decay_t<decltype(member)>>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("selection settings: bad value for '{}' ({})", key, e.what()),
                       {.key = fmt::format("/{}", key)});
    }
  };
  for (const auto& [key, value] : j.items()) {
    if (key == "features")
      get(key, s.features);
    else if (key == "resolution")
      get(key, s.resolution);
    else if (key == "featureQuality")
      get(key, s.featureQuality);
    else if (key == "frameStep")
      get(key, s.frameStep);
    else if (key == "maskedPixelsOnly")
      get(key, s.maskedPixelsOnly);
    else if (key == "components")
      get(key, s.components);
    else if (key == "lambdaDivisor")
      get(key, s.lambdaDivisor);
    else if (key == "maxExemplars")
      get(key, s.maxExemplars);
    else if (key == "densityFloor")
      get(key, s.densityFloor);
    else if (key == "allowRepeats")
      get(key, s.allowRepeats);
    else if (key == "emMaxIterations")
      get(key, s.emMaxIterations);
    else if (key == "emTolerance")
      get(key, s.emTolerance);
    else if (key == "emRegularization")
      get(key, s.emRegularization);
    else
      throw InputError(fmt::format("selection settings: unknown key '{}'", key), {.key = fmt::format("/{}", key)});
  }
}

void to_json(nlohmann::json& j, const SelectionResult& r) {
  nlohmann::json steps = nlohmann::json::array();
  for (const SelectionStep& s : r.steps)
    steps.push_back(
        {{"set_size", int(&s - r.steps.data()) + 1},
         {"frame", s.frame},
         {"criterion", s.criterion},
         {"accepted", s.accepted},
         {"runner_up", s.runnerUp ? nlohmann::json{{"frame", *s.runnerUp}, {"criterion", s.runnerUpCriterion}}
                                  : nlohmann::json(nullptr)}});
  nlohmann::json fits = nlohmann::json::array();
  for (const FrameFitInfo& f : r.fits)
    fits.push_back({{"frame", f.frame},
                    {"samples", f.samples},
                    {"iterations", f.iterations},
                    {"converged", f.converged},
                    {"mean_log_likelihood", f.meanLogLikelihood}});
  j = {{"exemplars", r.exemplars},
       {"validation_frame", r.validationFrame ? nlohmann::json(*r.validationFrame) : nlohmann::json(nullptr)},
       {"steps", steps},
       {"stop_reason", r.stopReason},
       {"candidates", r.candidates},
       {"skipped", r.skipped},
       {"notes", r.notes},
       {"features", r.features},
       {"dims", r.dims},
       {"components", r.components},
       {"samples", r.samples},
       {"lambda_max", r.lambdaMax},
       {"lambda", r.lambda},
       {"fits", fits},
       {"seconds", {{"fit", r.fitSeconds}, {"density", r.densitySeconds}, {"search", r.searchSeconds}}}};
}

double selectionCriterion(const std::vector<std::vector<float>>& logq, const std::vector<int>& set, int dims,
                          int components, double lambda) {
  if (set.empty() || logq.empty()) throw InternalError("selectionCriterion: empty set");
  const std::size_t n = logq[std::size_t(set[0])].size();
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double s = kNegInf;
    for (int f : set) s = logAddExp(s, double(logq[std::size_t(f)][i]));
    sum += s - std::log(double(set.size()));
  }
  return lambda * double(set.size()) * paramsPerFrame(components, dims) * std::log(double(n)) - 2.0 * sum;
}

SelectionResult selectExemplars(const SelectionData& data, const SelectionSettings& settings, const RunContext& ctx) {
  settings.validate();
  SelectionResult result;
  result.notes = data.notes;
  result.features = data.features;
  result.components = settings.components;
  if (data.frames.empty()) throw InputError("exemplar selection: no frames");

  // Shape and finiteness checks.
  int d = data.features.empty() ? int(data.frames.front().samples.cols()) : int(data.features.size());
  if (d < 1) throw InputError("exemplar selection: no features");
  if (result.features.empty())
    for (int j = 0; j < d; ++j) result.features.push_back(fmt::format("feature {}", j));
  std::int64_t n = 0;
  std::vector<std::int64_t> offsets;
  for (const SelectionFrame& f : data.frames) {
    if (f.samples.rows() > 0 && f.samples.cols() != d)
      throw InputError(
          fmt::format("exemplar selection: frame {} has {} features, expected {}", f.frame, f.samples.cols(), d),
          {.frame = f.frame});
    for (Eigen::Index i = 0; i < f.samples.rows(); ++i)
      for (int j = 0; j < d; ++j)
        if (!std::isfinite(f.samples(i, j)))
          throw InputError(fmt::format("exemplar selection: feature '{}' is not finite ({}) at sample {} of frame {}",
                                       result.features[std::size_t(j)], f.samples(i, j), i, f.frame),
                           {.frame = f.frame, .key = result.features[std::size_t(j)]});
    offsets.push_back(n);
    n += f.samples.rows();
  }
  if (n == 0) throw InputError("exemplar selection: no valid sample in any frame (all frames masked out)");
  result.dims = d;
  result.samples = n;
  result.lambdaMax = lambdaMax(settings.components, d);
  result.lambda = result.lambdaMax / settings.lambdaDivisor;

  std::vector<int> cand;  // indices into data.frames
  for (std::size_t i = 0; i < data.frames.size(); ++i) {
    const SelectionFrame& f = data.frames[i];
    if (f.samples.rows() < settings.components) {
      result.skipped.push_back(fmt::format("frame {}: {} valid samples, fewer than the {} GMM components", f.frame,
                                           f.samples.rows(), settings.components));
      continue;
    }
    cand.push_back(int(i));
    result.candidates.push_back(f.frame);
  }
  if (cand.empty())
    throw InputError(fmt::format("exemplar selection: no frame has at least {} valid samples (the GMM components)",
                                 settings.components));
  const int C = int(cand.size());

  // 1. Per-frame GMMs (eq. 18).
  auto t0 = std::chrono::steady_clock::now();
  const GmmSettings gmm = settings.gmmSettings();
  std::vector<GmmFit> fits(static_cast<std::size_t>(C));
  std::atomic<int> done{0};
  ctx.report(0.0, "fit GMMs");
  parallelFor(ctx, 0, C, [&](std::int64_t c) {
    const SelectionFrame& f = data.frames[std::size_t(cand[std::size_t(c)])];
    try {
      fits[std::size_t(c)] = fitGmm(f.samples, gmm, ctx, std::uint64_t(std::int64_t(f.frame)));
    } catch (const InputError& e) {
      throw InputError(fmt::format("exemplar selection: frame {}: {}", f.frame, e.message()), {.frame = f.frame});
    }
    ctx.report(double(++done) / C, "fit GMMs");
  });
  for (int c = 0; c < C; ++c) {
    const SelectionFrame& f = data.frames[std::size_t(cand[std::size_t(c)])];
    const GmmFit& g = fits[std::size_t(c)];
    result.fits.push_back({.frame = f.frame,
                           .samples = f.samples.rows(),
                           .iterations = g.iterations,
                           .converged = g.converged,
                           .meanLogLikelihood = g.logLikelihoods.empty() ? 0.0 : g.logLikelihoods.back()});
  }
  result.fitSeconds = secondsSince(t0);

  // 2. ln q_f(x_i) over Φ_all, floor included (spec §1.5 step 1).
  t0 = std::chrono::steady_clock::now();
  const double logFloor = settings.densityFloor > 0.0 ? std::log(settings.components * settings.densityFloor) : kNegInf;
  std::vector<std::vector<float>> logq(static_cast<std::size_t>(C), std::vector<float>(static_cast<std::size_t>(n)));
  struct Work {
    int c;
    int frame;
    std::int64_t b0, b1;
  };
  std::vector<Work> work;
  for (int c = 0; c < C; ++c)
    for (std::size_t fi = 0; fi < data.frames.size(); ++fi)
      for (std::int64_t b0 = 0; b0 < data.frames[fi].samples.rows(); b0 += kBlockRows)
        work.push_back({c, int(fi), b0, std::min<std::int64_t>(data.frames[fi].samples.rows(), b0 + kBlockRows)});
  done = 0;
  ctx.report(0.0, "densities");
  const int reportEvery = std::max<int>(1, int(work.size() / 100));
  parallelFor(ctx, 0, std::int64_t(work.size()), [&](std::int64_t w) {
    const Work& item = work[std::size_t(w)];
    const SampleMatrix& x = data.frames[std::size_t(item.frame)].samples;
    std::vector<double> lp(std::size_t(item.b1 - item.b0));
    fits[std::size_t(item.c)].model.logDensityRows(x, item.b0, item.b1, lp);
    float* out = logq[std::size_t(item.c)].data() + offsets[std::size_t(item.frame)] + item.b0;
    for (std::size_t i = 0; i < lp.size(); ++i) out[i] = float(logAddExp(lp[i], logFloor));
    int k = ++done;
    if (k % reportEvery == 0) ctx.report(double(k) / double(work.size()), "densities");
  });
  ctx.report(1.0, "densities");
  result.densitySeconds = secondsSince(t0);

  // 3. Greedy search with early stopping (spec §1.4–1.5).
  t0 = std::chrono::steady_clock::now();
  ctx.report(0.0, "greedy search");
  const double lnN = std::log(double(n));
  const double perFrame = result.lambda * paramsPerFrame(settings.components, d) * lnN;
  std::vector<double> logS(std::size_t(n), kNegInf);
  std::vector<char> used(std::size_t(C), 0);
  std::vector<double> score(static_cast<std::size_t>(C));
  double previous = std::numeric_limits<double>::infinity();
  const int maxSteps = settings.maxExemplars + 1;
  result.stopReason = "no candidate left";
  for (int step = 1; step <= maxSteps; ++step) {
    parallelFor(ctx, 0, C, [&](std::int64_t c) {
      if (used[std::size_t(c)] && !settings.allowRepeats) {
        score[std::size_t(c)] = std::numeric_limits<double>::infinity();
        return;
      }
      const float* q = logq[std::size_t(c)].data();
      double sum = 0.0;
      for (std::int64_t i = 0; i < n; ++i) sum += logAddExp(logS[std::size_t(i)], double(q[i]));
      sum -= double(n) * std::log(double(step));
      score[std::size_t(c)] = perFrame * step - 2.0 * sum;
    });
    int best = -1;
    for (int c = 0; c < C; ++c) {
      if (used[std::size_t(c)] && !settings.allowRepeats) continue;
      if (std::isnan(score[std::size_t(c)]))
        throw InternalError(
            fmt::format("exemplar selection: criterion of frame {} is NaN", result.candidates[std::size_t(c)]));
      if (best < 0 || score[std::size_t(c)] < score[std::size_t(best)]) best = c;
    }
    if (best < 0) break;
    int second = -1;
    for (int c = 0; c < C; ++c) {
      if (c == best || (used[std::size_t(c)] && !settings.allowRepeats)) continue;
      if (second < 0 || score[std::size_t(c)] < score[std::size_t(second)]) second = c;
    }
    const int frame = result.candidates[std::size_t(best)];
    const double e = score[std::size_t(best)];
    SelectionStep rec{.frame = frame, .criterion = e};
    if (second >= 0) {
      rec.runnerUp = result.candidates[std::size_t(second)];
      rec.runnerUpCriterion = score[std::size_t(second)];
    }
    if (e > previous) {
      result.steps.push_back(rec);
      result.validationFrame = frame;
      result.stopReason = "criterion increased";
      break;
    }
    if (step == maxSteps) {
      result.steps.push_back(rec);
      result.validationFrame = frame;
      result.stopReason = "maximum reached";
      break;
    }
    rec.accepted = true;
    result.steps.push_back(rec);
    result.exemplars.push_back(frame);
    used[std::size_t(best)] = 1;
    previous = e;
    const float* q = logq[std::size_t(best)].data();
    for (std::int64_t i = 0; i < n; ++i) logS[std::size_t(i)] = logAddExp(logS[std::size_t(i)], double(q[i]));
    ctx.report(double(step) / maxSteps, "greedy search");
  }
  ctx.report(1.0, "greedy search");
  result.searchSeconds = secondsSince(t0);
  return result;
}

}  // namespace plume::learn
