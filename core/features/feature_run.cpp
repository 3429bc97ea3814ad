#include "features/feature_run.h"

#include <cmath>
#include <set>

#include "features/feature_io.h"
#include "features/frame_features.h"
#include "util/fs.h"

namespace plume::features {

json::Json computeFeatureSequence(const scene::Scene& scene, const FeatureRunOptions& options, const RunContext& ctx) {
  using json::Json;
  for (int f : options.frames)
    if (f < scene.frameStart || f > scene.frameEnd)
      throw InputError(fmt::format("frame {} is outside the scene's range {}–{}", f, scene.frameStart, scene.frameEnd),
                       {.file = scene.origin, .frame = f});
  options.settings.validate();
  Json frames = Json::array();
  Json channels = Json::object();
  std::int64_t nonFiniteTotal = 0;
  double seconds = 0.0;
  std::set<std::string> names;
  for (std::size_t i = 0; i < options.frames.size(); ++i) {
    const int frame = options.frames[i];
    ctx.report(double(i) / double(options.frames.size()), "features");
    FrameFeatures f = computeFrameFeatures(scene, frame, options.settings, ctx);
    seconds += f.timings.total;
    Json fj = {{"frame", frame}, {"seconds", f.timings.total}};
    for (const auto& [name, values] : f.channels) {
      names.insert(name);
      double lo = 1e300, hi = -1e300;
      std::int64_t bad = 0;
      for (float v : values) {
        if (!std::isfinite(v)) {
          ++bad;
          continue;
        }
        lo = std::min(lo, double(v));
        hi = std::max(hi, double(v));
      }
      nonFiniteTotal += bad;
      Json& c = channels[name];
      if (c.is_null()) c = {{"min", lo}, {"max", hi}, {"non_finite", 0}};
      c["min"] = std::min(c.value("min", lo), lo);
      c["max"] = std::max(c.value("max", hi), hi);
      c["non_finite"] = c.value("non_finite", std::int64_t(0)) + bad;
    }
    if (!options.outDir.empty()) {
      Json meta = {{"scene", scene.origin},
                   {"preset", options.preset},
                   {"settings",
                    {{"width", options.settings.width},
                     {"height", options.settings.height},
                     {"step_voxels", options.settings.stepVoxels},
                     {"supersamples", options.settings.supersamples},
                     {"ambient_directions", options.settings.ambientDirections}}}};
      writeFeatureFrame(options.outDir, f, meta);
      fj["file"] = featureImagePath(options.outDir, frame).string();
      if (options.previews) {
        Json previews = Json::array();
        for (const auto& p : writeFeaturePreviews(options.outDir, f)) previews.push_back(p.string());
        fj["previews"] = previews;
      }
    }
    frames.push_back(fj);
  }
  ctx.report(1.0, "features");
  return {{"scene", scene.origin},
          {"preset", options.preset},
          {"frames", frames},
          {"channels", channels},
          {"channel_names", std::vector<std::string>(names.begin(), names.end())},
          {"non_finite", nonFiniteTotal},
          {"all_finite", nonFiniteTotal == 0},
          {"seconds_per_frame", options.frames.empty() ? 0.0 : seconds / double(options.frames.size())},
          {"out", options.outDir.string()}};
}

}  // namespace plume::features
