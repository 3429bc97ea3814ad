#include "scene/scene.h"

#include <cmath>

#include <glm/gtc/constants.hpp>

#include "scene/builtin/builtin_scenes.h"
#include "scene/scene_file.h"

namespace plume::scene {

double phaseHG(double g, double cosTheta) {
  double denom = 1.0 + g * g - 2.0 * g * cosTheta;
  return (1.0 - g * g) / (4.0 * glm::pi<double>() * denom * std::sqrt(denom));
}

Scene openScene(const std::string& spec, const RunContext& ctx) {
  if (spec.rfind("builtin:", 0) == 0) return builtin::openBuiltinScene(spec, ctx);
  std::filesystem::path p(spec);
  if (!std::filesystem::exists(p))
    throw InputError("scene not found (expected builtin:NAME, a scene JSON file or a folder with scene.json)",
                     {.file = spec});
  if (std::filesystem::is_directory(p)) {
    if (std::filesystem::exists(p / "scene.json")) return readSceneFile(p / "scene.json");
    throw InputError("folder has no scene.json", {.file = spec});
  }
  return readSceneFile(p);
}

}  // namespace plume::scene
