#include "features/feature_request.h"

#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "util/error.h"

namespace plume::features {
namespace {

enum class Pass { Core, Light, Gradient, MeanFreePath, Temperature, ObjectId, Normals, Curvatures, Velocity, Silhouette };

/// The dependency table of feature_request.h: each raw channel's pass, in catalog order.
struct ChannelPass {
  const char* name;
  Pass pass;
};
constexpr ChannelPass kChannelPasses[] = {
    {"intensity_r", Pass::Light},
    {"intensity_g", Pass::Light},
    {"intensity_b", Pass::Light},
    {"intensity_l", Pass::Light},
    {"intensity_astar", Pass::Light},
    {"intensity_bstar", Pass::Light},
    {"intensity_l_tonemapped", Pass::Light},
    {"intensity_l_gradient", Pass::Gradient},
    {"transmittance", Pass::Core},
    {"mean_free_path", Pass::MeanFreePath},
    {"temperature", Pass::Temperature},
    {"mask", Pass::Core},
    {"object_id", Pass::ObjectId},
    {"apparent_normal_x", Pass::Normals},
    {"apparent_normal_y", Pass::Normals},
    {"apparent_normal_z", Pass::Normals},
    {"gaussian_curvature", Pass::Curvatures},
    {"mean_curvature", Pass::Curvatures},
    {"silhouette_distance", Pass::Silhouette},
    {"apparent_relative_velocity_u", Pass::Velocity},
    {"apparent_relative_velocity_v", Pass::Velocity},
    {"apparent_relative_velocity_norm", Pass::Velocity},
};

/// Each basis pair and the raw channel it is computed from (basis_fields.h).
struct BasisInput {
  const char* pair;
  const char* input;
};
constexpr BasisInput kBasisInputs[] = {{"intensity_gradient", "intensity_l_tonemapped"},
                                       {"silhouette_guided", "silhouette_distance"},
                                       {"apparent_normal", "apparent_normal_x"},
                                       {"apparent_relative_velocity", "apparent_relative_velocity_u"},
                                       {"mean_free_path_gradient", "mean_free_path"}};

Pass passOf(const std::string& channel) {
  for (const ChannelPass& c : kChannelPasses)
    if (channel == c.name) return c.pass;
  throw InternalError(fmt::format("no pass for feature channel '{}'", channel));
}

const char* inputOf(const std::string& pair) {
  for (const BasisInput& b : kBasisInputs)
    if (pair == b.pair) return b.input;
  return nullptr;
}

/// The pair of a basis name: `x_perp` / `x_para` → `x`; a pair name stays; "" when unknown.
std::string pairOf(const std::string& name) {
  if (inputOf(name)) return name;
  for (const char* suffix : {"_perp", "_para"}) {
    const std::string s = suffix;
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      const std::string pair = name.substr(0, name.size() - s.size());
      if (inputOf(pair)) return pair;
    }
  }
  return "";
}

bool isChannel(const std::string& name) {
  return std::any_of(std::begin(kChannelPasses), std::end(kChannelPasses),
                     [&](const ChannelPass& c) { return name == c.name; });
}

std::string knownList() {
  std::string out;
  for (const ChannelPass& c : kChannelPasses) out += (out.empty() ? "" : ", ") + std::string(c.name);
  for (const BasisInput& b : kBasisInputs) out += ", " + std::string(b.pair) + "_perp|_para";
  return out;
}

}  // namespace

const std::vector<std::string>& knownChannels() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const ChannelPass& c : kChannelPasses) v.emplace_back(c.name);
    return v;
  }();
  return names;
}

const std::vector<std::string>& knownBasisPairs() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const BasisInput& b : kBasisInputs) v.emplace_back(b.pair);
    return v;
  }();
  return names;
}

FeatureRequest FeatureRequest::all() { return {}; }

FeatureRequest FeatureRequest::of(const std::vector<std::string>& channels, const std::vector<std::string>& bases) {
  FeatureRequest r;
  r.everything = false;
  for (const std::string& c : channels) {
    if (!isChannel(c))
      throw InputError(fmt::format("unknown feature channel '{}' (known: {})", c, knownList()), {.key = c});
    r.channels.insert(c);
  }
  for (const std::string& b : bases) {
    const std::string pair = pairOf(b);
    if (pair.empty()) throw InputError(fmt::format("unknown basis '{}' (known: {})", b, knownList()), {.key = b});
    r.bases.insert(pair);
  }
  return r;
}

FeatureRequest FeatureRequest::named(const std::vector<std::string>& names) {
  std::vector<std::string> channels, bases;
  for (const std::string& n : names) (isChannel(n) ? channels : bases).push_back(n);
  return of(channels, bases);
}

void FeatureRequest::add(const FeatureRequest& other) {
  everything = everything || other.everything;
  channels.insert(other.channels.begin(), other.channels.end());
  bases.insert(other.bases.begin(), other.bases.end());
}

nlohmann::json FeatureRequest::toJson() const {
  if (everything) return {{"everything", true}};
  return {{"channels", std::vector<std::string>(channels.begin(), channels.end())},
          {"bases", std::vector<std::string>(bases.begin(), bases.end())}};
}

bool FeaturePlan::computes(const std::string& channel) const {
  for (const ChannelPlan& c : channels)
    if (c.name == channel) return c.computed;
  return false;
}

std::set<std::string> FeaturePlan::layers() const {
  std::set<std::string> out;
  for (const ChannelPlan& c : channels) {
    if (!c.computed) continue;
    if (isChannel(c.name)) {
      out.insert(c.name);
    } else {
      out.insert(c.name + ".x");
      out.insert(c.name + ".y");
    }
  }
  return out;
}

nlohmann::json FeaturePlan::toJson() const {
  nlohmann::json computed = nlohmann::json::object(), skipped = nlohmann::json::object();
  for (const ChannelPlan& c : channels) (c.computed ? computed : skipped)[c.name] = c.reason;
  return {{"computed", computed}, {"skipped", skipped}};
}

FeaturePlan planFeatures(const FeatureRequest& request, const FeatureSettings& settings,
                         const std::vector<ChannelEntry>& catalog) {
  // Why each pass runs: the first consumer that turned it on.
  std::map<Pass, std::string> why;
  auto need = [&](Pass p, const std::string& reason) { why.emplace(p, reason); };
  need(Pass::Core, "always computed: the mask and the statistics read it");
  std::set<std::string> pairs;
  if (request.everything) {
    for (const ChannelPass& c : kChannelPasses) need(c.pass, "requested (all channels)");
    for (const BasisInput& b : kBasisInputs) pairs.insert(b.pair);
  } else {
    for (const std::string& c : request.channels) need(passOf(c), "requested");
    pairs = request.bases;
    for (const std::string& pair : pairs) need(passOf(inputOf(pair)), "input of the " + pair + " bases");
  }
  if (why.count(Pass::Gradient)) need(Pass::Light, "the lightness gradient is taken of it");
  if (settings.adaptiveSamples > settings.supersamples)
    need(Pass::Light, "adaptive sampling finds its edge pixels from the intensity");

  std::map<std::string, const ChannelEntry*> exists;
  for (const ChannelEntry& e : catalog) exists[e.name] = &e;
  FeaturePlan plan;
  auto decide = [&](const std::string& name, bool wanted, const std::string& reason) {
    const auto it = exists.find(name);
    ChannelPlan c{name, false, ""};
    if (it != exists.end() && !it->second->yielded)
      c.reason = "not in this scene: " + it->second->reason;
    else if (!wanted)
      c.reason = "not requested";
    else
      c = {name, true, reason};
    plan.channels.push_back(c);
    return c.computed;
  };
  for (const ChannelPass& c : kChannelPasses) {
    const auto it = why.find(c.pass);
    decide(c.name, it != why.end(), it != why.end() ? it->second : "");
  }
  for (const BasisInput& b : kBasisInputs) {
    const bool wanted = pairs.count(b.pair) != 0;
    const std::string reason = request.everything ? "requested (all bases)" : "requested";
    const bool computed = decide(std::string(b.pair) + "_perp", wanted, reason);
    decide(std::string(b.pair) + "_para", wanted, reason);
    if (computed) plan.basisPairs.insert(b.pair);
  }
  plan.light = why.count(Pass::Light) != 0;
  plan.gradient = why.count(Pass::Gradient) != 0;
  plan.meanFreePath = why.count(Pass::MeanFreePath) != 0;
  plan.temperature = why.count(Pass::Temperature) != 0;
  plan.objectId = why.count(Pass::ObjectId) != 0;
  plan.normals = why.count(Pass::Normals) != 0;
  plan.curvatures = why.count(Pass::Curvatures) != 0;
  plan.velocity = why.count(Pass::Velocity) != 0;
  plan.silhouette = why.count(Pass::Silhouette) != 0;
  return plan;
}

}  // namespace plume::features
