#pragma once
/// Builtin scenes (`builtin:NAME?key=value&...`), needing no download:
///   rising-smoke  Plume's buoyant smoke simulation, orbiting camera, warm key / cool fill / rim
///   fire          the same solver with fuel, flame and temperature in Kelvin (blackbody emission)
///   sphere        a static analytic ball with an extinction scale and an optional density schedule
///   hybrid        smoke flowing around a solid sphere that is also a surface mesh
///   surface       surfaces only: a deforming blob and a static box, no medium; shape=sphere gives
///                 builtin:sphere's ball as a UV-sphere mesh with its camera and lights
#include <map>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace plume::scene::builtin {

struct BuiltinOption {
  std::string key;
  std::string defaultValue;
  std::string help;
};

struct BuiltinInfo {
  std::string name;
  std::string description;
  std::vector<BuiltinOption> options;
};

/// Every builtin scene with its options.
const std::vector<BuiltinInfo>& builtinScenes();

/// Opens `builtin:NAME?k=v&...`. Unknown names and options, and malformed values, are
/// InputErrors that list what is allowed.
Scene openBuiltinScene(const std::string& spec, const RunContext& ctx);

/// An analytic ball density over a cubic lattice (for tests): `profile` "hard" (anti-aliased
/// edge one voxel wide), "smooth" (1 − (r/R)², C0 at the edge) or "gaussian" (σ = R/2, cut at 2R).
DenseGrid makeBallDensity(int resolution, const glm::dvec3& center, double radius, const std::string& profile,
                          const Box3& domain);

}  // namespace plume::scene::builtin
