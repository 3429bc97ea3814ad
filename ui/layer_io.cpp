#include "ui/layer_io.h"

#include <fmt/format.h>

#include "util/error.h"

namespace plume::ui {

Image layerFromFile(const std::filesystem::path& file, LayerKind kind, int width, int height) {
  if (!std::filesystem::exists(file)) throw InputError("no such picture", {.file = file.string()});
  const Image in = readImage(file);  // InputError naming the file when it is not a picture
  if (in.width != width || in.height != height)
    throw InputError(fmt::format("the picture is {}×{} but the exemplar is {}×{}", in.width, in.height, width, height),
                     {.file = file.string()});
  const int channels = layerChannels(kind);
  Image out(width, height, channels, 0.0f);
  const std::size_t n = std::size_t(width) * height;
  const int colour = std::min(in.channels, 3);  // the picture's colour channels (1 or 3)
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &in.pixels[i * std::size_t(in.channels)];
    const float r = p[0], g = p[colour > 1 ? 1 : 0], b = p[colour > 2 ? 2 : 0];
    float* o = &out.pixels[i * std::size_t(channels)];
    if (channels == 1) {
      o[0] = (r + g + b) / 3.0f;
    } else {
      o[0] = r;
      o[1] = g;
      o[2] = b;
      o[3] = in.channels == 4 || in.channels == 2 ? p[in.channels - 1] : 1.0f;
    }
  }
  return out;
}

std::unique_ptr<LayerPatch> importLayerCommand(const project::Project& project, int frame, LayerKind kind,
                                               const std::filesystem::path& file) {
  const learn::ExemplarAnnotation* e = project.exemplar(frame);
  if (!e) throw InputError(fmt::format("frame {} is not an exemplar", frame), {.frame = frame});
  return replaceLayerCommand(project, frame, kind, layerFromFile(file, kind, e->width, e->height),
                             fmt::format("import {} from {}", layerName(kind), file.filename().string()));
}

std::unique_ptr<LayerPatch> replaceLayerCommand(const project::Project& project, int frame, LayerKind kind,
                                                const Image& after, std::string label) {
  const learn::ExemplarAnnotation& e = *project.exemplar(frame);
  if (after.width != e.width || after.height != e.height || after.channels != layerChannels(kind))
    throw InternalError(fmt::format("a {} layer of {}x{}x{} for an exemplar of {}x{}", layerName(kind), after.width,
                                    after.height, after.channels, e.width, e.height));
  const Image& current = layerImage(e, kind);
  const bool created = current.empty();
  const Image before = created ? Image(e.width, e.height, after.channels, 0.0f) : current;
  if (before.channels != after.channels)
    throw InternalError(fmt::format("the {} layer of frame {} has {} channels", layerName(kind), frame, before.channels));
  return LayerPatch::fromImages(frame, kind, before, after, {0, 0, e.width, e.height}, created, std::move(label));
}

void exportLayer(const Image& layer, LayerKind kind, const std::filesystem::path& file) {
  if (layer.empty()) throw InputError(fmt::format("the {} layer is empty: nothing to export", layerName(kind)));
  if (std::filesystem::exists(file))
    throw InputError("the file exists: Plume writes a new one (choose another name)", {.file = file.string()});
  writeImage(file, layer, false);
}

}  // namespace plume::ui
