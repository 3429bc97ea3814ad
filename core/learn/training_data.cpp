#include "learn/training_data.h"

#include <cmath>
#include <set>

#include <fmt/format.h>

namespace plume::learn {

const std::vector<std::string>& canonicalFeatureOrder() {
  static const std::vector<std::string> order = {"intensity_l",
                                                 "intensity_astar",
                                                 "intensity_bstar",
                                                 "intensity_l_gradient",
                                                 "gaussian_curvature",
                                                 "mean_curvature",
                                                 "apparent_normal_x",
                                                 "apparent_normal_y",
                                                 "apparent_normal_z",
                                                 "apparent_relative_velocity_u",
                                                 "apparent_relative_velocity_v",
                                                 "apparent_relative_velocity_norm",
                                                 "transmittance",
                                                 "mean_free_path",
                                                 "silhouette_distance",
                                                 "temperature"};
  return order;
}

const std::vector<std::string>& canonicalBasisOrder() {
  static const std::vector<std::string> order = {"intensity_gradient_para",
                                                 "intensity_gradient_perp",
                                                 "silhouette_guided_para",
                                                 "silhouette_guided_perp",
                                                 "apparent_normal_para",
                                                 "apparent_normal_perp",
                                                 "apparent_relative_velocity_para",
                                                 "apparent_relative_velocity_perp",
                                                 "mean_free_path_gradient_para",
                                                 "mean_free_path_gradient_perp"};
  return order;
}

int FeatureStack::featureIndex(const std::string& name) const {
  for (int i = 0; i < dims(); ++i)
    if (featureNames[i] == name) return i;
  return -1;
}

int FeatureStack::basisIndex(const std::string& name) const {
  for (int i = 0; i < basisCount(); ++i)
    if (basisNames[i] == name) return i;
  return -1;
}

namespace {

void checkUnique(const std::vector<std::string>& names, const char* what, const ErrorContext& ctx) {
  std::set<std::string> seen;
  for (const auto& n : names)
    if (!seen.insert(n).second) throw InputError(fmt::format("duplicate {} name '{}'", what, n), ctx);
}

ErrorContext withKey(ErrorContext ctx, const std::string& key) {
  ctx.key = key;
  return ctx;
}

}  // namespace

void FeatureStack::validate(const ErrorContext& ctx) const {
  if (width <= 0 || height <= 0)
    throw InputError(fmt::format("feature stack has a bad size {}×{}", width, height), ctx);
  checkUnique(featureNames, "feature", ctx);
  checkUnique(basisNames, "basis", ctx);
  const std::size_t n = std::size_t(width) * height;
  if (values.size() != n * featureNames.size())
    throw InputError(fmt::format("feature stack holds {} values, expected {}×{}×{}", values.size(), width, height,
                                 featureNames.size()),
                     ctx);
  if (bases.size() != n * basisNames.size() * 2)
    throw InputError(fmt::format("feature stack holds {} basis values, expected {}×{}×{}×2", bases.size(), width,
                                 height, basisNames.size()),
                     ctx);
  if (!mask.empty() && mask.size() != n)
    throw InputError(fmt::format("mask has {} values, expected {}", mask.size(), n), withKey(ctx, "mask"));
  const int d = dims();
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < d; ++k)
      if (!std::isfinite(values[i * d + k]))
        throw InputError(fmt::format("feature '{}' is not finite ({}) at pixel ({}, {})", featureNames[k],
                                     values[i * d + k], i % width, i / width),
                         withKey(ctx, featureNames[k]));
  const int nb = basisCount();
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < nb * 2; ++j)
      if (!std::isfinite(bases[i * nb * 2 + j]))
        throw InputError(
            fmt::format("basis '{}' is not finite at pixel ({}, {})", basisNames[j / 2], i % width, i / width),
            withKey(ctx, basisNames[j / 2]));
}

FeatureStack featureStackFromChannels(const std::map<std::string, std::vector<float>>& channels, int width, int height,
                                      const ErrorContext& ctx) {
  if (width <= 0 || height <= 0)
    throw InputError(fmt::format("feature channels have a bad size {}×{}", width, height), ctx);
  const std::size_t n = std::size_t(width) * height;
  auto sized = [&](const std::string& name) -> const std::vector<float>* {
    auto it = channels.find(name);
    if (it == channels.end()) return nullptr;
    if (it->second.size() != n)
      throw InputError(
          fmt::format("channel '{}' has {} values, expected {}×{}", name, it->second.size(), width, height),
          withKey(ctx, name));
    return &it->second;
  };
  FeatureStack s;
  s.width = width;
  s.height = height;
  std::vector<const std::vector<float>*> feats;
  for (const auto& name : canonicalFeatureOrder())
    if (const auto* c = sized(name)) {
      s.featureNames.push_back(name);
      feats.push_back(c);
    }
  std::vector<std::pair<const std::vector<float>*, const std::vector<float>*>> bs;
  for (const auto& name : canonicalBasisOrder()) {
    const auto* bx = sized(name + ".x");
    const auto* by = sized(name + ".y");
    if (!bx && !by) continue;
    if (!bx || !by)
      throw InputError(fmt::format("basis '{}' has only one component", name), withKey(ctx, name + (bx ? ".y" : ".x")));
    s.basisNames.push_back(name);
    bs.push_back({bx, by});
  }
  const int d = s.dims(), nb = s.basisCount();
  s.values.resize(n * d);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < d; ++k) s.values[i * d + k] = (*feats[k])[i];
  s.bases.resize(n * nb * 2);
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < nb; ++j) {
      s.bases[(i * nb + j) * 2] = (*bs[j].first)[i];
      s.bases[(i * nb + j) * 2 + 1] = (*bs[j].second)[i];
    }
  if (const auto* m = sized("mask")) s.mask = *m;
  s.validate(ctx);
  return s;
}

void ExemplarTargets::validate(const ErrorContext& ctx) const {
  if (width <= 0 || height <= 0)
    throw InputError(fmt::format("exemplar targets have a bad size {}×{}", width, height), ctx);
  const std::size_t n = std::size_t(width) * height;
  auto check = [&](const std::vector<float>& v, std::size_t per, const char* name, bool optional) {
    if (optional && v.empty()) return;
    if (v.size() != n * per)
      throw InputError(fmt::format("exemplar '{}' has {} values, expected {}", name, v.size(), n * per),
                       withKey(ctx, name));
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw InputError(
            fmt::format("exemplar '{}' is not finite at pixel ({}, {})", name, (i / per) % width, (i / per) / width),
            withKey(ctx, name));
  };
  check(rgba, 4, "rgba", false);
  check(orientationX, 1, "orientation_x", false);
  check(orientationY, 1, "orientation_y", false);
  check(strokeWidth, 1, "width", false);
  check(strokeLength, 1, "length", false);
  check(alpha, 1, "alpha", true);
  if (!labels.empty()) {
    if (labels.size() != n)
      throw InputError(fmt::format("exemplar 'labels' has {} values, expected {}", labels.size(), n),
                       withKey(ctx, "labels"));
    for (int l : labels)
      if (l < 0) throw InputError(fmt::format("negative region label {}", l), withKey(ctx, "labels"));
  }
}

ExemplarTargets makeTargets(std::vector<float> rgba, const DenseAnnotation& dense, std::vector<float> alpha,
                            std::vector<int> labels) {
  ExemplarTargets t;
  t.width = dense.width;
  t.height = dense.height;
  t.rgba = std::move(rgba);
  t.orientationX = dense.orientationX;
  t.orientationY = dense.orientationY;
  t.strokeWidth = dense.strokeWidth;
  t.strokeLength = dense.strokeLength;
  t.alpha = std::move(alpha);
  t.labels = std::move(labels);
  t.validate();
  return t;
}

}  // namespace plume::learn
