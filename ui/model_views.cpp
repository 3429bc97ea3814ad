#include "ui/model_views.h"

#include <algorithm>
#include <cmath>

namespace plume::ui {

const std::vector<std::string>& modelViewNames() {
  static const std::vector<std::string> names = {"model_colour", "model_width", "model_length", "model_orientation"};
  return names;
}

bool isModelView(const std::string& name) { return name.rfind("model_", 0) == 0; }

ModelViews makeModelViews(int frame, std::uint64_t version, const learn::TransferredFields& t,
                          const std::vector<float>& mask) {
  auto f = std::make_shared<features::FrameFeatures>();
  f->frame = frame;
  f->width = t.width;
  f->height = t.height;
  f->channels["model_width"] = t.strokeWidth;
  f->channels["model_length"] = t.strokeLength;
  f->channels["model_orientation.x"] = t.orientationX;
  f->channels["model_orientation.y"] = t.orientationY;
  if (mask.size() == std::size_t(t.width) * t.height) f->channels["mask"] = mask;
  ModelViews m{.frame = frame, .version = version, .fields = f};
  for (const char* name : {"model_width", "model_length", "model_orientation"})
    m.views[name] = std::make_shared<const FeatureView>(makeView(*f, name));
  // The transferred colour as painted: sRGB, straight alpha.
  FeatureView colour{.name = "model_colour", .kind = ViewKind::Intensity, .width = t.width, .height = t.height};
  colour.rgba.resize(t.color.size());
  for (std::size_t i = 0; i < t.color.size(); ++i)
    colour.rgba[i] = std::uint8_t(std::lround(std::clamp(t.color[i], 0.0f, 1.0f) * 255.0f));
  m.views["model_colour"] = std::make_shared<const FeatureView>(std::move(colour));
  return m;
}

}  // namespace plume::ui
