#include "ui/canvas_textures.h"

#include <algorithm>
#include <cmath>

namespace plume::ui {
namespace {

std::uint8_t toByte(float v) { return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

}  // namespace

std::vector<std::uint8_t> layerTexels(const Image& layer, LayerKind kind, const PixelRect& rect) {
  std::vector<std::uint8_t> out(std::size_t(rect.width()) * rect.height() * 4);
  std::uint8_t* o = out.data();
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x, o += 4) {
      const float* p = &layer.pixels[(std::size_t(y) * layer.width + x) * layer.channels];
      if (kind == LayerKind::Mask) {
        o[0] = o[1] = o[2] = 0;
        o[3] = toByte(0.6f * (1.0f - p[0]));
      } else {
        for (int k = 0; k < 3; ++k) o[k] = toByte(p[std::min(k, layer.channels - 1)]);
        o[3] = layer.channels >= 4 ? toByte(p[3]) : 255;
      }
    }
  return out;
}

ImTextureID imguiTexture(const gpu::Texture2D& texture) {
  return reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(texture.id()));
}

void CanvasTextures::clear() {
  layers_.clear();
  views_.clear();
}

std::size_t CanvasTextures::sync(const project::Project& project, const std::vector<Change>& changes) {
  std::size_t texels = 0;
  for (const Change& c : changes) {
    const learn::ExemplarAnnotation* e = project.exemplar(c.frame);
    if (c.exemplars || !e) {
      for (LayerKind k : {LayerKind::Color, LayerKind::Mask, LayerKind::Regions}) layers_.erase({c.frame, k});
      continue;
    }
    if (!c.layer) continue;
    auto it = layers_.find({c.frame, *c.layer});
    if (it == layers_.end()) continue;  // made whole on first use
    const Image& img = layerImage(*e, *c.layer);
    if (img.empty() || img.width != it->second.width() || img.height != it->second.height()) {
      layers_.erase(it);
      continue;
    }
    const PixelRect r = c.rect.clipped(img.width, img.height);
    if (r.empty()) continue;
    const std::vector<std::uint8_t> texels8 = layerTexels(img, *c.layer, r);
    it->second.uploadRgba8(texels8.data(), r.x0, r.y0, r.width(), r.height());
    texels += std::size_t(r.width()) * r.height();
  }
  return texels;
}

const gpu::Texture2D* CanvasTextures::layer(const project::Project& project, int frame, LayerKind kind) {
  const learn::ExemplarAnnotation* e = project.exemplar(frame);
  if (!e) return nullptr;
  const Image& img = layerImage(*e, kind);
  if (img.empty()) return nullptr;
  auto it = layers_.find({frame, kind});
  if (it == layers_.end()) {
    gpu::Texture2D t = gpu::Texture2D::create(img.width, img.height, gpu::TextureFormat::Rgba8);
    const std::vector<std::uint8_t> texels = layerTexels(img, kind, {0, 0, img.width, img.height});
    t.uploadRgba8(texels.data(), 0, 0, img.width, img.height);
    it = layers_.emplace(std::make_pair(frame, kind), std::move(t)).first;
  }
  return &it->second;
}

const gpu::Texture2D* CanvasTextures::view(int frame, const FeatureView& v, std::uint64_t version) {
  auto it = views_.find({frame, v.name});
  if (it == views_.end() || it->second.version != version || it->second.texture.width() != v.width ||
      it->second.texture.height() != v.height) {
    gpu::Texture2D t = gpu::Texture2D::create(v.width, v.height, gpu::TextureFormat::Rgba8);
    t.uploadRgba8(v.rgba.data(), 0, 0, v.width, v.height);
    it = views_.insert_or_assign(std::make_pair(frame, v.name), ViewTexture{std::move(t), version}).first;
  }
  return &it->second.texture;
}

}  // namespace plume::ui
