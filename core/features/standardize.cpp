#include "features/standardize.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"
#include "util/json_reader.h"

namespace plume::features {

void StandardizationSettings::validate() const {
  if (!(toneInfinity > 0.0 && toneOne > 0.0 && toneOne < toneInfinity))
    throw InputError(fmt::format("standardization toneOne {} must lie in (0, toneInfinity {})", toneOne, toneInfinity));
  if (!(q >= 0.0 && q < 100.0)) throw InputError(fmt::format("standardization q {} is outside [0, 100)", q));
  if (!(maskTransmittance > 0.0 && maskTransmittance <= 1.0))
    throw InputError(fmt::format("standardization maskTransmittance {} is outside (0, 1]", maskTransmittance));
  if (!(gradientSigmas >= 0.0 && std::isfinite(gradientSigmas)))
    throw InputError(fmt::format("standardization gradientSigmas {} must be ≥ 0", gradientSigmas));
}

double toneMappedLightness(const StandardizationSettings& s, double lstar) {
  const double r = s.toneOne / s.toneInfinity;
  const double theta = std::log((1.0 + r) / (1.0 - r));
  return s.toneInfinity * std::tanh(theta * lstar / 200.0);
}

void to_json(nlohmann::json& j, const StandardizationStats& s) {
  j = nlohmann::json{{"settings",
                      {{"toneInfinity", s.settings.toneInfinity},
                       {"toneOne", s.settings.toneOne},
                       {"q", s.settings.q},
                       {"maskTransmittance", s.settings.maskTransmittance},
                       {"gradientSigmas", s.settings.gradientSigmas}}},
                     {"frames", s.frames},
                     {"lightnessMin", s.lightnessMin},
                     {"lightnessMax", s.lightnessMax},
                     {"aMean", s.aMean},
                     {"bMean", s.bMean},
                     {"abScale", s.abScale},
                     {"gradientMax", s.gradientMax},
                     {"curvatureScale", s.curvatureScale},
                     {"velocityScale", s.velocityScale},
                     {"meanFreePathScale", s.meanFreePathScale},
                     {"temperatureScale", s.temperatureScale},
                     {"silhouetteMax", s.silhouetteMax}};
}

void from_json(const nlohmann::json& j, StandardizationStats& s) {
  json::Reader r(j, "<standardization>");
  json::Reader set = r.at("settings");
  s.settings.toneInfinity = set.at("toneInfinity").number();
  s.settings.toneOne = set.at("toneOne").number();
  s.settings.q = set.at("q").number();
  s.settings.maskTransmittance = set.at("maskTransmittance").number();
  s.settings.gradientSigmas = set.at("gradientSigmas").number();
  set.finish();
  s.settings.validate();
  s.frames = r.at("frames").integer();
  s.lightnessMin = r.at("lightnessMin").number();
  s.lightnessMax = r.at("lightnessMax").number();
  s.aMean = r.at("aMean").number();
  s.bMean = r.at("bMean").number();
  s.abScale = r.at("abScale").number();
  s.gradientMax = r.at("gradientMax").number();
  s.curvatureScale = r.at("curvatureScale").number();
  s.velocityScale = r.at("velocityScale").number();
  s.meanFreePathScale = r.at("meanFreePathScale").number();
  s.temperatureScale = r.at("temperatureScale").number();
  s.silhouetteMax = r.at("silhouetteMax").number();
  r.finish();
}

namespace {

using Channels = std::map<std::string, std::vector<float>>;

const std::vector<float>* find(const Channels& c, const char* name) {
  auto it = c.find(name);
  return it == c.end() ? nullptr : &it->second;
}

/// Pixel count shared by every channel; throws when they differ.
std::size_t pixelCount(const Channels& c) {
  std::size_t n = 0;
  bool first = true;
  for (const auto& [name, v] : c) {
    if (first)
      n = v.size();
    else if (v.size() != n)
      throw InputError(fmt::format("standardization: channel '{}' has {} values, others {}", name, v.size(), n));
    first = false;
  }
  return n;
}

/// NumPy's linear-interpolation percentile p ∈ [0, 100] of a copy of v; 0 for an empty set.
double percentile(std::vector<float> v, double p) {
  if (v.empty()) return 0.0;
  const double rank = p / 100.0 * double(v.size() - 1);
  const std::size_t lo = std::size_t(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(lo), v.end());
  const double a = v[lo];
  if (hi == lo) return a;
  const double b = *std::min_element(v.begin() + std::ptrdiff_t(lo) + 1, v.end());
  return a + (rank - double(lo)) * (b - a);
}

double positiveOr1(double v) {
  return (v > 0.0 && std::isfinite(v)) ? v : 1.0;
}

}  // namespace

StandardizationAccumulator::StandardizationAccumulator(StandardizationSettings settings) : settings_(settings) {
  settings_.validate();
}

void StandardizationAccumulator::add(const Channels& c) {
  const std::size_t n = pixelCount(c);
  const std::vector<float>* tr = find(c, "transmittance");
  auto masked = [&](std::size_t i) { return !tr || double((*tr)[i]) < settings_.maskTransmittance; };
  auto finite = [](float v) { return std::isfinite(v); };
  ++frames_;
  if (const auto* l = find(c, "intensity_l"))
    for (float v : *l) {
      if (!finite(v)) continue;
      const double t = toneMappedLightness(settings_, v);
      lightMin_ = anyLight_ ? std::min(lightMin_, t) : t;
      lightMax_ = anyLight_ ? std::max(lightMax_, t) : t;
      anyLight_ = true;
    }
  const auto* a = find(c, "intensity_astar");
  const auto* b = find(c, "intensity_bstar");
  if (a && b)
    for (std::size_t i = 0; i < n; ++i) {
      const double av = double((*a)[i]) / 100.0, bv = double((*b)[i]) / 100.0;
      if (!std::isfinite(av) || !std::isfinite(bv)) continue;
      aMin_ = abCount_ > 0 ? std::min(aMin_, av) : av;
      aMax_ = abCount_ > 0 ? std::max(aMax_, av) : av;
      bMin_ = abCount_ > 0 ? std::min(bMin_, bv) : bv;
      bMax_ = abCount_ > 0 ? std::max(bMax_, bv) : bv;
      aSum_ += av;
      bSum_ += bv;
      abCount_ += 1.0;
    }
  if (const auto* g = find(c, "intensity_l_gradient"))
    for (std::size_t i = 0; i < n; ++i)
      if (masked(i) && finite((*g)[i])) {
        const double v = std::abs(double((*g)[i]));
        gradSum_ += v;
        gradSq_ += v * v;
        gradCount_ += 1.0;
      }
  auto collect = [&](const char* name, std::vector<float>& into) {
    if (const auto* v = find(c, name))
      for (std::size_t i = 0; i < n; ++i)
        if (masked(i) && finite((*v)[i])) into.push_back(std::abs((*v)[i]));
  };
  collect("gaussian_curvature", curvG_);
  collect("mean_curvature", curvM_);
  collect("apparent_relative_velocity_u", velU_);
  collect("apparent_relative_velocity_v", velV_);
  collect("mean_free_path", mfp_);
  collect("temperature", temp_);
  if (const auto* v = find(c, "apparent_relative_velocity_norm"))
    for (float x : *v)
      if (finite(x)) velocityMax_ = std::max(velocityMax_, double(std::abs(x)));
  if (const auto* s = find(c, "silhouette_distance"))
    for (float x : *s) {
      if (!finite(x)) continue;
      silhouetteMax_ = anySilhouette_ ? std::max(silhouetteMax_, double(x)) : double(x);
      anySilhouette_ = true;
    }
}

StandardizationStats StandardizationAccumulator::finish() const {
  StandardizationStats s;
  s.settings = settings_;
  s.frames = frames_;
  const double p = 100.0 - settings_.q;
  if (anyLight_) {
    s.lightnessMin = lightMin_;
    s.lightnessMax = lightMax_;
  }
  if (abCount_ > 0) {
    s.aMean = aSum_ / abCount_;
    s.bMean = bSum_ / abCount_;
    s.abScale = positiveOr1(std::max({aMax_ - s.aMean, s.aMean - aMin_, bMax_ - s.bMean, s.bMean - bMin_}));
  }
  if (gradCount_ > 0) {
    const double mean = gradSum_ / gradCount_;
    const double var = std::max(0.0, gradSq_ / gradCount_ - mean * mean);
    s.gradientMax = positiveOr1(mean + settings_.gradientSigmas * std::sqrt(var));
  }
  const double pm = percentile(curvM_, p);
  s.curvatureScale = positiveOr1(std::max(percentile(curvG_, p), pm * pm));
  s.velocityScale = velocityMax_ > 1e-9 ? positiveOr1(std::max(percentile(velU_, p), percentile(velV_, p))) : 1.0;
  s.meanFreePathScale = positiveOr1(percentile(mfp_, p));
  s.temperatureScale = positiveOr1(percentile(temp_, p));
  s.silhouetteMax = anySilhouette_ ? positiveOr1(silhouetteMax_) : 1.0;
  return s;
}

Channels standardizeChannels(const Channels& raw, const StandardizationStats& s) {
  const std::size_t n = pixelCount(raw);
  Channels out;
  auto map = [&](const char* name, auto&& f) {
    const auto* v = find(raw, name);
    if (!v) return;
    std::vector<float> r(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = double((*v)[i]);
      r[i] = std::isfinite(x) ? float(f(x)) : 0.0f;
    }
    out[name] = std::move(r);
  };
  const double lightRange = s.lightnessMax - s.lightnessMin;
  map("intensity_l", [&](double x) {
    const double t = toneMappedLightness(s.settings, x) - s.lightnessMin;
    return -1.0 + 2.0 * t / (lightRange > 0.0 ? lightRange : 1.0);
  });
  const double ab = positiveOr1(s.abScale);
  map("intensity_astar", [&](double x) { return (x / 100.0 - s.aMean) / ab; });
  map("intensity_bstar", [&](double x) { return (x / 100.0 - s.bMean) / ab; });
  const double g = positiveOr1(s.gradientMax);
  map("intensity_l_gradient", [&](double x) { return 2.0 * std::clamp(x, 0.0, g) / g - 1.0; });
  const double c = positiveOr1(s.curvatureScale);
  map("gaussian_curvature", [&](double x) { return x / c; });
  map("mean_curvature", [&](double x) { return x / std::sqrt(c); });
  const double v = positiveOr1(s.velocityScale);
  for (const char* name :
       {"apparent_relative_velocity_u", "apparent_relative_velocity_v", "apparent_relative_velocity_norm"})
    map(name, [&](double x) { return x / v; });
  map("transmittance", [](double x) { return 2.0 * x - 1.0; });
  const double m = positiveOr1(s.meanFreePathScale);
  map("mean_free_path", [&](double x) { return 2.0 * x / m - 1.0; });
  const double t = positiveOr1(s.temperatureScale);
  map("temperature", [&](double x) { return 2.0 * x / t - 1.0; });
  const double xi = positiveOr1(s.silhouetteMax);
  map("silhouette_distance", [&](double x) { return x / xi; });
  for (const char* name : {"apparent_normal_x", "apparent_normal_y", "apparent_normal_z"})
    map(name, [](double x) { return x; });
  return out;
}

}  // namespace plume::features
