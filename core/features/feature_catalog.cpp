#include "features/feature_catalog.h"

#include <algorithm>

namespace plume::features {

std::vector<ChannelEntry> featureCatalog(const scene::Scene& scene) {
  const std::vector<std::string> volumeChannels = scene.volume ? scene.volume->channels() : std::vector<std::string>{};
  auto has = [&](const char* c) {
    return std::find(volumeChannels.begin(), volumeChannels.end(), c) != volumeChannels.end();
  };
  bool animatedSurface = false;
  for (const scene::Surface& s : scene.surfaces)
    animatedSurface = animatedSurface || (s.source && s.source->animated());

  const bool content = scene.hasMedium() || scene.hasSurfaces();
  const std::string contentReason = scene.hasMedium() && scene.hasSurfaces() ? "medium and surfaces"
                                    : scene.hasMedium()                      ? "medium"
                                    : scene.hasSurfaces()                    ? "surfaces (δ limit at the first hit)"
                                                                             : "nothing to see";
  const bool temperature = scene.hasMedium() && has(scene::channel::kTemperature);
  const bool volumeMotion = scene.hasMedium() && (has(scene::channel::kVelocity) || scene.camera.animated());
  const bool surfaceMotion = scene.hasSurfaces() && (animatedSurface || scene.camera.animated());
  const bool motion = volumeMotion || surfaceMotion;
  const std::string motionReason =
      volumeMotion    ? (has(scene::channel::kVelocity) ? "the volume has a velocity grid" : "the camera moves")
      : surfaceMotion ? (animatedSurface ? "a surface deforms or moves" : "the camera moves over surfaces")
                      : "static: no velocity grid, no camera motion, no moving surface";

  std::vector<ChannelEntry> out;
  auto add = [&](std::string name, std::string paper, std::string meaning, bool yielded, std::string reason) {
    out.push_back({std::move(name), std::move(paper), std::move(meaning), yielded, std::move(reason)});
  };
  for (const char* c : {"r", "g", "b"})
    add(std::string("intensity_") + c, "§5.2.1 eq. 9–10", "single-scattered and emitted radiance (linear)", content,
        contentReason);
  add("intensity_l", "§5.2.1", "CIE L* of the intensity", content, contentReason);
  add("intensity_astar", "§5.2.1", "CIE a* of the intensity", content, contentReason);
  add("intensity_bstar", "§5.2.1", "CIE b* of the intensity", content, contentReason);
  add("intensity_l_tonemapped", "§5.2.1", "tone-mapped lightness", content, contentReason);
  add("intensity_l_gradient", "§5.2.1", "magnitude of the tone-mapped lightness gradient (per pixel)", content,
      contentReason);
  add("transmittance", "§5.2.6 eq. 15", "fraction of the background seen through the pixel", content, contentReason);
  add("mean_free_path", "§5.2.7 eq. 16", "apparent mean free path, 𝓘[1/(σ + σ_ε)], in [0, 2000]", content,
      contentReason);
  add("temperature", "§5.2.4 eq. 13", "apparent temperature (K)", temperature,
      temperature ? "the volume has a temperature grid" : "no temperature grid");
  add("mask", "§5.2", "pixels the medium or a surface covers", content, contentReason);
  add("object_id", "§5.2", "surface object id (0 medium or nothing), for region labels", content, contentReason);
  for (const char* c : {"x", "y", "z"})
    add(std::string("apparent_normal_") + c, "§5.2.3 eq. 11–12", "apparent normal in view space", content,
        contentReason);
  add("gaussian_curvature", "§5.2.2", "apparent Gaussian curvature (1/length²)", content, contentReason);
  add("mean_curvature", "§5.2.2", "apparent mean curvature (1/length)", content, contentReason);
  add("silhouette_distance", "§5.2.8 eq. 17", "expected signed distance from silhouettes (image widths)", content,
      contentReason);
  for (const char* c : {"u", "v", "norm"})
    add(std::string("apparent_relative_velocity_") + c, "§5.2.5 eq. 14", "screen velocity relative to the camera",
        motion, motionReason);
  // The ten basis fields (§5.4, spec §6): each pair's normalised input (perp) and its −90°
  // rotation (para), smoothed over a temporal window; stored as layers <basis>.x / <basis>.y.
  struct Pair {
    const char* name;
    const char* input;
    bool yielded;
    std::string reason;
  };
  const Pair pairs[] = {{"intensity_gradient", "gradient of the tone-mapped lightness", content, contentReason},
                        {"silhouette_guided", "gradient of the distance from silhouettes", content, contentReason},
                        {"apparent_normal", "screen part (n_x, n_y) of the apparent normal", content, contentReason},
                        {"apparent_relative_velocity", "apparent relative velocity (u, v)", motion, motionReason},
                        {"mean_free_path_gradient", "gradient of the apparent mean free path", content, contentReason}};
  for (const Pair& p : pairs) {
    add(std::string(p.name) + "_perp", "§5.4 (basis)", std::string("unit ") + p.input + ", smoothed in space-time",
        p.yielded, p.reason);
    add(std::string(p.name) + "_para", "§5.4 (basis)", std::string("the perp basis rotated by −90° (") + p.input + ")",
        p.yielded, p.reason);
  }
  return out;
}

}  // namespace plume::features
