#include "ui/commands.h"

#include <algorithm>

#include <fmt/format.h>

#include "util/error.h"

namespace plume::ui {
namespace {

std::size_t strokeBytes(const std::optional<learn::StrokeAnnotation>& s) {
  return s ? sizeof(*s) + s->points.size() * sizeof(glm::dvec2) : 0;
}

std::size_t imageBytes(const Image& img) { return img.pixels.size() * sizeof(float); }

}  // namespace

learn::ExemplarAnnotation& exemplarFor(project::Project& project, int frame) {
  learn::ExemplarAnnotation* e = project.exemplar(frame);
  if (!e) throw InternalError(fmt::format("an edit refers to frame {}, which is not an exemplar", frame));
  return *e;
}

const char* layerName(LayerKind kind) {
  switch (kind) {
    case LayerKind::Color: return "colour";
    case LayerKind::Mask: return "mask";
    case LayerKind::Regions: return "regions";
  }
  return "?";
}

int layerChannels(LayerKind kind) { return kind == LayerKind::Mask ? 1 : 4; }

Image& layerImage(learn::ExemplarAnnotation& e, LayerKind kind) {
  switch (kind) {
    case LayerKind::Color: return e.color;
    case LayerKind::Mask: return e.mask;
    case LayerKind::Regions: return e.regions;
  }
  throw InternalError("unknown layer kind");
}

const Image& layerImage(const learn::ExemplarAnnotation& e, LayerKind kind) {
  return layerImage(const_cast<learn::ExemplarAnnotation&>(e), kind);
}

PixelRect PixelRect::united(const PixelRect& o) const {
  if (o.empty()) return *this;
  if (empty()) return o;
  return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
}

PixelRect PixelRect::clipped(int w, int h) const {
  return {std::clamp(x0, 0, w), std::clamp(y0, 0, h), std::clamp(x1, 0, w), std::clamp(y1, 0, h)};
}

// ---- LayerPatch ----------------------------------------------------------------------------

LayerPatch::LayerPatch(int frame, LayerKind kind, PixelRect rect, int channels, std::vector<float> before,
                       std::vector<float> after, bool created, std::string label)
    : frame_(frame), kind_(kind), rect_(rect), channels_(channels), before_(std::move(before)),
      after_(std::move(after)), created_(created), label_(std::move(label)) {
  const std::size_t n = std::size_t(std::max(0, rect.width())) * std::size_t(std::max(0, rect.height())) *
                        std::size_t(channels);
  if (before_.size() != n || after_.size() != n)
    throw InternalError(fmt::format("layer patch of {}×{}×{} holds {} / {} values", rect.width(), rect.height(),
                                    channels, before_.size(), after_.size()));
}

std::unique_ptr<LayerPatch> LayerPatch::fromImages(int frame, LayerKind kind, const Image& before,
                                                   const Image& after, PixelRect rect, bool created,
                                                   std::string label) {
  if (before.width != after.width || before.height != after.height || before.channels != after.channels)
    throw InternalError("layer patch from images of different shapes");
  rect = rect.clipped(after.width, after.height);
  const int c = after.channels;
  std::vector<float> b, a;
  b.reserve(std::size_t(rect.width()) * rect.height() * c);
  a.reserve(b.capacity());
  for (int y = rect.y0; y < rect.y1; ++y) {
    const std::size_t row = (std::size_t(y) * after.width + rect.x0) * c;
    const std::size_t n = std::size_t(rect.width()) * c;
    b.insert(b.end(), before.pixels.begin() + std::ptrdiff_t(row), before.pixels.begin() + std::ptrdiff_t(row + n));
    a.insert(a.end(), after.pixels.begin() + std::ptrdiff_t(row), after.pixels.begin() + std::ptrdiff_t(row + n));
  }
  return std::make_unique<LayerPatch>(frame, kind, rect, c, std::move(b), std::move(a), created, std::move(label));
}

void LayerPatch::write(project::Project& project, const std::vector<float>& pixels) const {
  learn::ExemplarAnnotation& e = exemplarFor(project, frame_);
  Image& img = layerImage(e, kind_);
  if (img.empty()) img = Image(e.width, e.height, channels_, 0.0f);
  if (img.channels != channels_ || rect_.x1 > img.width || rect_.y1 > img.height)
    throw InternalError(fmt::format("the {} layer of frame {} no longer fits its edit", layerName(kind_), frame_));
  const std::size_t n = std::size_t(rect_.width()) * channels_;
  for (int y = rect_.y0; y < rect_.y1; ++y)
    std::copy_n(pixels.begin() + std::ptrdiff_t(std::size_t(y - rect_.y0) * n), n,
                img.pixels.begin() + std::ptrdiff_t((std::size_t(y) * img.width + rect_.x0) * channels_));
}

void LayerPatch::apply(project::Project& project) { write(project, after_); }

void LayerPatch::revert(project::Project& project) {
  if (created_) {
    layerImage(exemplarFor(project, frame_), kind_) = Image();
    return;
  }
  write(project, before_);
}

std::size_t LayerPatch::bytes() const { return sizeof(*this) + (before_.size() + after_.size()) * sizeof(float); }

// ---- StrokeEdit ----------------------------------------------------------------------------

StrokeEdit::StrokeEdit(int frame, std::size_t index, std::optional<learn::StrokeAnnotation> before,
                       std::optional<learn::StrokeAnnotation> after)
    : frame_(frame), index_(index), before_(std::move(before)), after_(std::move(after)) {
  if (!before_ && !after_) throw InternalError("a stroke edit needs a stroke before or after");
}

std::unique_ptr<StrokeEdit> StrokeEdit::insert(int frame, std::size_t index, learn::StrokeAnnotation stroke) {
  return std::make_unique<StrokeEdit>(frame, index, std::nullopt, std::move(stroke));
}

std::unique_ptr<StrokeEdit> StrokeEdit::erase(const project::Project& project, int frame, std::size_t index) {
  const learn::ExemplarAnnotation* e = project.exemplar(frame);
  if (!e || index >= e->strokes.size())
    throw InternalError(fmt::format("no stroke {} on frame {} to remove", index, frame));
  return std::make_unique<StrokeEdit>(frame, index, e->strokes[index], std::nullopt);
}

void StrokeEdit::set(project::Project& project, int frame, std::size_t index,
                     const std::optional<learn::StrokeAnnotation>& from,
                     const std::optional<learn::StrokeAnnotation>& to) {
  auto& strokes = exemplarFor(project, frame).strokes;
  const std::size_t limit = strokes.size() + (from ? 0 : 1);
  if (index >= limit) throw InternalError(fmt::format("stroke {} of frame {} is out of range", index, frame));
  const auto at = strokes.begin() + std::ptrdiff_t(index);
  if (from && to)
    *at = *to;
  else if (from)
    strokes.erase(at);
  else
    strokes.insert(at, *to);
}

void StrokeEdit::apply(project::Project& project) { set(project, frame_, index_, before_, after_); }
void StrokeEdit::revert(project::Project& project) { set(project, frame_, index_, after_, before_); }
std::size_t StrokeEdit::bytes() const { return sizeof(*this) + strokeBytes(before_) + strokeBytes(after_); }

std::string StrokeEdit::label() const {
  if (before_ && after_) return "edit stroke";
  return before_ ? "delete stroke" : "add stroke";
}

// ---- StrokeListEdit, PaletteEdit, CommandGroup ----------------------------------------------

std::size_t StrokeListEdit::bytes() const {
  std::size_t n = sizeof(*this);
  for (const auto& s : before_) n += strokeBytes(s);
  for (const auto& s : after_) n += strokeBytes(s);
  return n;
}

std::size_t PaletteEdit::bytes() const {
  std::size_t n = sizeof(*this);
  for (const Palette* p : {&before_, &after_}) {
    n += p->swatches.size() * sizeof(glm::vec3);
    for (const auto& l : p->labels) n += sizeof(l) + l.name.size();
  }
  return n;
}

void CommandGroup::apply(project::Project& project) {
  for (auto& c : commands_) c->apply(project);
}

void CommandGroup::revert(project::Project& project) {
  for (auto it = commands_.rbegin(); it != commands_.rend(); ++it) (*it)->revert(project);
}

std::size_t CommandGroup::bytes() const {
  std::size_t n = sizeof(*this);
  for (const auto& c : commands_) n += c->bytes();
  return n;
}

Change CommandGroup::change() const {
  if (commands_.empty()) return {};
  Change out = commands_.front()->change();
  for (const auto& c : commands_) {
    const Change x = c->change();
    out.strokes |= x.strokes;
    out.exemplars |= x.exemplars;
    out.style |= x.style;
    out.palette |= x.palette;
    if (x.layer) {
      out.rect = out.layer == x.layer ? out.rect.united(x.rect) : x.rect;
      out.layer = x.layer;
    }
  }
  return out;
}

std::vector<Change> CommandGroup::changes() const {
  std::vector<Change> out;
  for (const auto& c : commands_)
    for (const Change& x : c->changes()) out.push_back(x);
  return out;
}

// ---- ExemplarEdit --------------------------------------------------------------------------

ExemplarEdit::ExemplarEdit(learn::ExemplarAnnotation exemplar, bool add) : exemplar_(std::move(exemplar)), add_(add) {}

std::unique_ptr<ExemplarEdit> ExemplarEdit::remove(const project::Project& project, int frame) {
  const learn::ExemplarAnnotation* e = project.exemplar(frame);
  if (!e) throw InternalError(fmt::format("frame {} is not an exemplar", frame));
  return std::make_unique<ExemplarEdit>(*e, false);
}

void ExemplarEdit::insert(project::Project& project) const {
  if (project.exemplar(exemplar_.frame))
    throw InternalError(fmt::format("frame {} is an exemplar already", exemplar_.frame));
  auto at = std::find_if(project.exemplars.begin(), project.exemplars.end(),
                         [&](const learn::ExemplarAnnotation& e) { return e.frame > exemplar_.frame; });
  project.exemplars.insert(at, exemplar_);
}

void ExemplarEdit::erase(project::Project& project) const {
  exemplarFor(project, exemplar_.frame);
  std::erase_if(project.exemplars, [&](const learn::ExemplarAnnotation& e) { return e.frame == exemplar_.frame; });
}

void ExemplarEdit::apply(project::Project& project) { add_ ? insert(project) : erase(project); }
void ExemplarEdit::revert(project::Project& project) { add_ ? erase(project) : insert(project); }

std::size_t ExemplarEdit::bytes() const {
  std::size_t n = sizeof(*this) + imageBytes(exemplar_.color) + imageBytes(exemplar_.mask) +
                  imageBytes(exemplar_.regions);
  for (const auto& s : exemplar_.strokes) n += strokeBytes(s);
  return n;
}

std::string ExemplarEdit::label() const {
  return fmt::format("{} exemplar {}", add_ ? "add" : "remove", exemplar_.frame);
}

}  // namespace plume::ui
