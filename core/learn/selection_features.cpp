#include "learn/selection_features.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "features/frame_features.h"
#include "features/standardize.h"
#include "util/error.h"

namespace plume::learn {

std::vector<int> candidateFrames(int first, int last, int step) {
  if (step < 1) throw InputError(fmt::format("candidate frames: step {} must be ≥ 1", step), {.key = "frameStep"});
  std::vector<int> out;
  if (last < first) return out;
  for (int f = first + step - 1; f <= last; f += step) out.push_back(f);
  if (out.empty()) out.push_back(last);
  return out;
}

SelectionData computeSelectionData(const scene::Scene& scene, const SelectionSettings& settings,
                                   const RunContext& ctx) {
  settings.validate();
  features::FeatureSettings fs = features::presetSettings(settings.featureQuality);
  fs.width = settings.resolution;
  fs.height = 0;
  const std::vector<int> frames = candidateFrames(scene.frameStart, scene.frameEnd, settings.frameStep);
  // Only the selection's features, and the mask and transmittance its statistics read.
  std::vector<std::string> wanted = {"mask", "transmittance"};
  for (const std::string& name : settings.features)
    if (std::find(features::knownChannels().begin(), features::knownChannels().end(), name) !=
        features::knownChannels().end())
      wanted.push_back(name);
  const features::FeatureRequest request = features::FeatureRequest::of(wanted);

  // Raw channels of every candidate (only those needed are kept), pooled statistics.
  struct Raw {
    int frame;
    std::map<std::string, std::vector<float>> channels;
  };
  std::vector<Raw> raws;
  features::StandardizationAccumulator acc;
  ctx.report(0.0, "selection features");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // The feature engine's own stages are folded into this one.
    RunContext inner = ctx;
    inner.progress = [&ctx, i, count = frames.size()](double f, std::string_view) {
      ctx.report((double(i) + std::clamp(f, 0.0, 1.0)) / double(count), "selection features");
    };
    features::FrameFeatures ff = features::computeFrameFeatures(scene, frames[i], fs, inner, request);
    acc.add(ff.channels);
    Raw r{frames[i], {}};
    for (const std::string& name : settings.features)
      if (ff.has(name)) r.channels[name] = ff.channel(name);
    // standardizeChannels needs these for its statistics-free channels and the mask.
    for (const char* extra : {"mask", "transmittance"})
      if (ff.has(extra)) r.channels[extra] = ff.channel(extra);
    raws.push_back(std::move(r));
    ctx.report(double(i + 1) / double(frames.size()), "selection features");
  }
  features::StandardizationStats stats = acc.finish();

  SelectionData data;
  // Features present in no frame are left out; present in some only is an error.
  for (const std::string& name : settings.features) {
    int have = 0;
    int missingFrame = 0;
    for (const Raw& r : raws) {
      if (r.channels.count(name))
        ++have;
      else
        missingFrame = r.frame;
    }
    if (have == 0) {
      data.notes.push_back(fmt::format("feature '{}' is not yielded by this scene; left out", name));
      continue;
    }
    if (have != int(raws.size()))
      throw InputError(fmt::format("selection features: feature '{}' is missing in frame {} but present in others",
                                   name, missingFrame),
                       {.frame = missingFrame, .key = name});
    data.features.push_back(name);
  }
  if (data.features.empty()) throw InputError("selection features: none of the requested features exists");
  data.notes.push_back(fmt::format("features computed at {} px wide ({} preset), standardised over {} candidate frames",
                                   settings.resolution, settings.featureQuality, raws.size()));

  for (Raw& r : raws) {
    std::map<std::string, std::vector<float>> std = features::standardizeChannels(r.channels, stats);
    const std::size_t pixels = r.channels.at(data.features.front()).size();
    const std::vector<float>* mask = r.channels.count("mask") ? &r.channels.at("mask") : nullptr;
    std::vector<std::size_t> rows;
    for (std::size_t p = 0; p < pixels; ++p)
      if (!settings.maskedPixelsOnly || !mask || (*mask)[p] > 0.5f) rows.push_back(p);
    SelectionFrame f;
    f.frame = r.frame;
    f.samples.resize(Eigen::Index(rows.size()), Eigen::Index(data.features.size()));
    for (std::size_t j = 0; j < data.features.size(); ++j) {
      const std::string& name = data.features[j];
      auto it = std.find(name);
      // Channels standardizeChannels does not know are used raw.
      const std::vector<float>& values = it != std.end() ? it->second : r.channels.at(name);
      for (std::size_t i = 0; i < rows.size(); ++i) {
        float v = values[rows[i]];
        if (!std::isfinite(v))
          throw InputError(fmt::format("selection features: feature '{}' is not finite ({}) at pixel {} of frame {}",
                                       name, v, rows[i], r.frame),
                           {.frame = r.frame, .key = name});
        f.samples(Eigen::Index(i), Eigen::Index(j)) = v;
      }
    }
    data.frames.push_back(std::move(f));
    r.channels.clear();
  }
  return data;
}

}  // namespace plume::learn
