#include "ui/palette.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace plume::ui {
namespace {

using project::LabelColor;
using project::labelColor;

/// The colour as 8-bit values, so a label's colour survives a PNG unchanged.
glm::vec3 quantized(glm::vec3 c) {
  const LabelColor q = labelColor(c);
  return glm::vec3(q[0], q[1], q[2]) / 255.0f;
}

bool colorTaken(const project::Project& p, glm::vec3 c, int except = -1) {
  for (std::size_t i = 0; i < p.labels.size(); ++i)
    if (int(i) != except && labelColor(p.labels[i].color) == labelColor(c)) return true;
  return false;
}

glm::vec3 hsvToRgb(float h, float s, float v) {
  const float k[3] = {5.0f, 3.0f, 1.0f};
  glm::vec3 out;
  for (int i = 0; i < 3; ++i) {
    const float t = std::fmod(k[i] + h * 6.0f, 6.0f);
    out[i] = v - v * s * std::clamp(std::min(t, 4.0f - t), 0.0f, 1.0f);
  }
  return out;
}

/// A patch of every exemplar's region layer replacing the pixels of colour `from` by `to`
/// (`to` null: cleared). Only layers holding `from` get one.
std::vector<std::unique_ptr<Command>> repaintLabel(const project::Project& p, LabelColor from,
                                                   std::optional<glm::vec3> to, const std::string& label) {
  std::vector<std::unique_ptr<Command>> out;
  for (const learn::ExemplarAnnotation& e : p.exemplars) {
    const Image& g = e.regions;
    if (g.empty() || g.channels < 4) continue;
    Image after = g;
    PixelRect dirty;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        float* px = &after.at(x, y, 0);
        if (px[3] < 0.5f || labelColor({px[0], px[1], px[2]}) != from) continue;
        for (int k = 0; k < 4; ++k) px[k] = to ? (k < 3 ? (*to)[k] : 1.0f) : 0.0f;
        dirty = dirty.united({x, y, x + 1, y + 1});
      }
    if (!dirty.empty())
      out.push_back(LayerPatch::fromImages(e.frame, LayerKind::Regions, g, after, dirty, false, label));
  }
  return out;
}

std::unique_ptr<Command> paletteChange(const project::Project& p, PaletteEdit::Palette after, std::string label,
                                       std::vector<std::unique_ptr<Command>> layers = {}) {
  auto edit = std::make_unique<PaletteEdit>(PaletteEdit::of(p), std::move(after), label);
  if (layers.empty()) return edit;
  layers.insert(layers.begin(), std::move(edit));
  return std::make_unique<CommandGroup>(std::move(layers), std::move(label));
}

}  // namespace

glm::vec3 nextLabelColor(const project::Project& p) {
  // Golden-angle hues from orange, two saturations: distinct for dozens of labels.
  for (int i = 0; i < 256; ++i) {
    const float h = std::fmod(0.08f + 0.381966f * float(i + int(p.labels.size())), 1.0f);
    const glm::vec3 c = quantized(hsvToRgb(h, i % 2 ? 0.55f : 0.85f, 0.95f));
    if (!colorTaken(p, c)) return c;
  }
  return {1.0f, 1.0f, 1.0f};
}

std::unique_ptr<Command> addLabel(const project::Project& p, project::RegionLabel label) {
  label.color = quantized(label.color);
  if (colorTaken(p, label.color)) return nullptr;
  PaletteEdit::Palette after = PaletteEdit::of(p);
  const std::string what = fmt::format("add label '{}'", label.name);
  after.labels.push_back(std::move(label));
  return paletteChange(p, std::move(after), what);
}

std::unique_ptr<Command> renameLabel(const project::Project& p, int index, const std::string& name) {
  if (index < 0 || index >= int(p.labels.size()) || p.labels[std::size_t(index)].name == name) return nullptr;
  PaletteEdit::Palette after = PaletteEdit::of(p);
  after.labels[std::size_t(index)].name = name;
  return paletteChange(p, std::move(after), fmt::format("rename label to '{}'", name));
}

std::unique_ptr<Command> recolorLabel(const project::Project& p, int index, glm::vec3 color) {
  color = quantized(color);
  if (index < 0 || index >= int(p.labels.size())) return nullptr;
  const project::RegionLabel& old = p.labels[std::size_t(index)];
  if (labelColor(old.color) == labelColor(color) || colorTaken(p, color, index)) return nullptr;
  PaletteEdit::Palette after = PaletteEdit::of(p);
  after.labels[std::size_t(index)].color = color;
  const std::string what = fmt::format("recolour label '{}'", old.name);
  return paletteChange(p, std::move(after), what, repaintLabel(p, labelColor(old.color), color, what));
}

std::unique_ptr<Command> removeLabel(const project::Project& p, int index) {
  if (index < 0 || index >= int(p.labels.size())) return nullptr;
  const project::RegionLabel& old = p.labels[std::size_t(index)];
  PaletteEdit::Palette after = PaletteEdit::of(p);
  after.labels.erase(after.labels.begin() + index);
  const std::string what = fmt::format("remove label '{}'", old.name);
  return paletteChange(p, std::move(after), what, repaintLabel(p, labelColor(old.color), std::nullopt, what));
}

std::unique_ptr<Command> addSwatch(const project::Project& p, glm::vec3 color) {
  for (const glm::vec3& s : p.swatches)
    if (labelColor(s) == labelColor(color)) return nullptr;
  PaletteEdit::Palette after = PaletteEdit::of(p);
  after.swatches.push_back(quantized(color));
  return paletteChange(p, std::move(after), "add swatch");
}

std::unique_ptr<Command> removeSwatch(const project::Project& p, int index) {
  if (index < 0 || index >= int(p.swatches.size())) return nullptr;
  PaletteEdit::Palette after = PaletteEdit::of(p);
  after.swatches.erase(after.swatches.begin() + index);
  return paletteChange(p, std::move(after), "remove swatch");
}

std::optional<int> labelAt(const project::Project& p, int frame, glm::vec2 q) {
  const learn::ExemplarAnnotation* e = p.exemplar(frame);
  if (!e || e->regions.empty() || e->regions.channels < 4) return std::nullopt;
  const int x = int(std::lround(q.x)), y = int(std::lround(q.y));
  if (x < 0 || y < 0 || x >= e->regions.width || y >= e->regions.height) return std::nullopt;
  const float* px = &e->regions.pixels[(std::size_t(y) * e->regions.width + x) * 4];
  if (px[3] < 0.5f) return std::nullopt;
  for (std::size_t i = 0; i < p.labels.size(); ++i)
    if (labelColor(p.labels[i].color) == labelColor({px[0], px[1], px[2]})) return int(i);
  return std::nullopt;
}

}  // namespace plume::ui
