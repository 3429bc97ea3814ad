#include "ui/brush.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace plume::ui {

float brushCoverage(const BrushSettings& b, float d) {
  const float radius = std::max(0.5f, 0.5f * b.size);
  const float rim = std::clamp(radius - d + 0.5f, 0.0f, 1.0f);  // anti-aliased edge
  const float inner = std::clamp(b.hardness, 0.0f, 1.0f) * radius;
  float soft = 1.0f;
  if (d > inner) {
    const float t = std::clamp((d - inner) / std::max(radius - inner, 1e-6f), 0.0f, 1.0f);
    soft = 1.0f - t * t * (3.0f - 2.0f * t);
  }
  return std::clamp(b.opacity, 0.0f, 1.0f) * std::min(rim, soft);
}

BrushStroke::BrushStroke(learn::ExemplarAnnotation& e, LayerKind kind, BrushMode mode, const BrushSettings& brush)
    : frame_(e.frame), kind_(kind), mode_(mode), brush_(brush) {
  if (kind == LayerKind::Regions) brush_.hardness = brush_.opacity = 1.0f;  // a label covers a pixel or not
  Image& layer = layerImage(e, kind);
  created_ = layer.empty();
  // A mask starts empty of medium where the artist paints medium in, full where they erase it.
  fill_ = kind == LayerKind::Mask && mode == BrushMode::Erase ? 1.0f : 0.0f;
  if (created_) layer = Image(e.width, e.height, layerChannels(kind), fill_);
  tilesX_ = (layer.width + kTile - 1) / kTile;
  tilesY_ = (layer.height + kTile - 1) / kTile;
  tiles_.resize(std::size_t(tilesX_) * tilesY_);
}

BrushStroke::Tile& BrushStroke::tile(const Image& layer, int tx, int ty) {
  auto& t = tiles_[std::size_t(ty) * tilesX_ + tx];
  if (!t) {
    t = std::make_unique<Tile>();
    const int c = layer.channels;
    t->before.assign(std::size_t(kTile) * kTile * c, 0.0f);
    t->coverage.assign(std::size_t(kTile) * kTile, 0.0f);
    for (int y = ty * kTile; y < std::min(layer.height, (ty + 1) * kTile); ++y)
      for (int x = tx * kTile; x < std::min(layer.width, (tx + 1) * kTile); ++x)
        for (int k = 0; k < c; ++k)
          t->before[(std::size_t(y - ty * kTile) * kTile + (x - tx * kTile)) * c + k] = layer.at(x, y, k);
  }
  return *t;
}

void BrushStroke::composite(float* px, const float* before, float a) const {
  if (kind_ == LayerKind::Regions) {  // labels are exact colours: no blending, no soft edge
    const bool on = a >= 0.5f;
    for (int k = 0; k < 4; ++k)
      px[k] = !on ? before[k] : mode_ == BrushMode::Erase ? 0.0f : k < 3 ? brush_.labelColor[k] : 1.0f;
    return;
  }
  if (kind_ == LayerKind::Mask) {
    px[0] = mode_ == BrushMode::Paint ? before[0] + (1.0f - before[0]) * a : before[0] * (1.0f - a);
    return;
  }
  if (mode_ == BrushMode::Erase) {
    for (int k = 0; k < 3; ++k) px[k] = before[k];
    px[3] = before[3] * (1.0f - a);
    return;
  }
  // Straight-alpha "over": the brush colour with alpha a over the pixel before the drag.
  const float ba = before[3];
  const float outA = a + ba * (1.0f - a);
  for (int k = 0; k < 3; ++k) {
    const float c = brush_.color[k];
    px[k] = outA > 0.0f ? (c * a + before[k] * ba * (1.0f - a)) / outA : before[k];
  }
  px[3] = outA;
}

PixelRect BrushStroke::dab(Image& layer, glm::vec2 c) {
  const float r = 0.5f * brush_.size + 1.0f;
  const PixelRect box = PixelRect{int(std::floor(c.x - r)), int(std::floor(c.y - r)), int(std::ceil(c.x + r)) + 1,
                                  int(std::ceil(c.y + r)) + 1}
                            .clipped(layer.width, layer.height);
  PixelRect changed;
  const int ch = layer.channels;
  for (int y = box.y0; y < box.y1; ++y)
    for (int x = box.x0; x < box.x1; ++x) {
      const float a = brushCoverage(brush_, glm::length(glm::vec2(x, y) - c));
      if (a <= 0.0f) continue;
      Tile& t = tile(layer, x / kTile, y / kTile);
      const std::size_t i = std::size_t(y % kTile) * kTile + std::size_t(x % kTile);
      if (a <= t.coverage[i]) continue;
      t.coverage[i] = a;
      composite(&layer.at(x, y, 0), &t.before[i * ch], a);
      changed = changed.united({x, y, x + 1, y + 1});
    }
  dirty_ = dirty_.united(changed);
  return changed;
}

PixelRect BrushStroke::dabTo(learn::ExemplarAnnotation& e, glm::vec2 p) {
  Image& layer = layerImage(e, kind_);
  if (!started_) {
    started_ = true;
    last_ = p;
    return dab(layer, p);
  }
  const float step = std::max(0.5f, brush_.spacing * brush_.size);
  const glm::vec2 d = p - last_;
  const float len = glm::length(d);
  PixelRect changed;
  float t = step - carry_;  // distance along the segment of the next dab
  for (; t <= len; t += step) changed = changed.united(dab(layer, last_ + d * (t / std::max(len, 1e-6f))));
  carry_ = len - (t - step);
  last_ = p;
  return changed;
}

std::unique_ptr<LayerPatch> BrushStroke::finish(learn::ExemplarAnnotation& e) {
  Image& layer = layerImage(e, kind_);
  if (dirty_.empty()) {
    if (created_) layer = Image();
    return nullptr;
  }
  // A layer created filled with non-zero values is recorded whole (LayerPatch creates zeros).
  if (created_ && fill_ != 0.0f) dirty_ = {0, 0, layer.width, layer.height};
  const int c = layer.channels;
  std::vector<float> before, after;
  before.reserve(std::size_t(dirty_.width()) * dirty_.height() * c);
  after.reserve(before.capacity());
  for (int y = dirty_.y0; y < dirty_.y1; ++y)
    for (int x = dirty_.x0; x < dirty_.x1; ++x) {
      const auto& t = tiles_[std::size_t(y / kTile) * tilesX_ + x / kTile];
      const std::size_t i = std::size_t(y % kTile) * kTile + std::size_t(x % kTile);
      for (int k = 0; k < c; ++k) {
        after.push_back(layer.at(x, y, k));
        before.push_back(t ? t->before[i * c + k] : layer.at(x, y, k));
      }
    }
  const char* what = mode_ == BrushMode::Erase ? "erase" : "paint";
  return std::make_unique<LayerPatch>(frame_, kind_, dirty_, c, std::move(before), std::move(after), created_,
                                      std::string(what) + " " + layerName(kind_));
}

}  // namespace plume::ui
