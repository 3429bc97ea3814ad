#include "ui/tools.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "ui/palette.h"
#include "util/error.h"

namespace plume::ui {
namespace {

/// Distance from p to the segment ab.
float segmentDistance(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
  const glm::vec2 d = b - a;
  const float len2 = glm::dot(d, d);
  const float t = len2 > 0.0f ? std::clamp(glm::dot(p - a, d) / len2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (a + t * d));
}

}  // namespace

const char* toolName(ToolKind kind) {
  switch (kind) {
    case ToolKind::Brush: return "Colour brush";
    case ToolKind::Stroke: return "Stroke";
    case ToolKind::Eraser: return "Eraser";
    case ToolKind::Eyedropper: return "Eyedropper";
    case ToolKind::Mask: return "Mask brush";
    case ToolKind::Region: return "Region brush";
    case ToolKind::Comb: return "Comb";
    case ToolKind::Select: return "Select / move";
  }
  return "?";
}

char toolShortcut(ToolKind kind) {
  switch (kind) {
    case ToolKind::Brush: return 'B';
    case ToolKind::Stroke: return 'S';
    case ToolKind::Eraser: return 'E';
    case ToolKind::Eyedropper: return 'I';
    case ToolKind::Mask: return 'M';
    case ToolKind::Region: return 'R';
    case ToolKind::Comb: return 'C';
    case ToolKind::Select: return 'V';
  }
  return '?';
}

const char* toolId(ToolKind kind) {
  switch (kind) {
    case ToolKind::Brush: return "brush";
    case ToolKind::Stroke: return "stroke";
    case ToolKind::Eraser: return "eraser";
    case ToolKind::Eyedropper: return "eyedropper";
    case ToolKind::Mask: return "mask";
    case ToolKind::Region: return "region";
    case ToolKind::Comb: return "comb";
    case ToolKind::Select: return "select";
  }
  return "?";
}

const char* eraseTargetName(EraseTarget t) {
  switch (t) {
    case EraseTarget::Color: return "colour";
    case EraseTarget::Mask: return "mask";
    case EraseTarget::Regions: return "regions";
    case EraseTarget::Strokes: return "strokes";
  }
  return "?";
}

double annotationScale(const learn::ExemplarAnnotation& e) {
  return double(std::max(e.width, e.height) - 1);
}

std::optional<glm::vec3> pickColor(const learn::ExemplarAnnotation& e, const Image* fallback, glm::vec2 p) {
  const int x = int(std::lround(p.x)), y = int(std::lround(p.y));
  if (x < 0 || y < 0 || x >= e.width || y >= e.height) return std::nullopt;
  if (!e.color.empty() && (e.color.channels < 4 || e.color.at(x, y, 3) >= 0.5f))
    return glm::vec3(e.color.at(x, y, 0), e.color.at(x, y, 1), e.color.at(x, y, 2));
  if (fallback && fallback->width == e.width && fallback->height == e.height && fallback->channels >= 3)
    return glm::vec3(fallback->at(x, y, 0), fallback->at(x, y, 1), fallback->at(x, y, 2));
  return std::nullopt;
}

int strokeAt(const learn::ExemplarAnnotation& e, glm::vec2 p, float slack) {
  const float s = float(annotationScale(e));
  int best = -1;
  float bestDistance = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < e.strokes.size(); ++i) {
    const auto& pts = e.strokes[i].points;
    float d = std::numeric_limits<float>::max();
    for (std::size_t k = 0; k + 1 < pts.size(); ++k)
      d = std::min(d, segmentDistance(p, glm::vec2(pts[k]) * s, glm::vec2(pts[k + 1]) * s));
    if (pts.size() == 1) d = glm::length(p - glm::vec2(pts[0]) * s);
    const float reach = 0.5f * float(e.strokes[i].width) * s + slack;
    if (d <= reach && d < bestDistance) {
      bestDistance = d;
      best = int(i);
    }
  }
  return best;
}

// ---- BrushTool -----------------------------------------------------------------------------

void BrushTool::press(ToolContext& ctx, const PointerEvent& e) {
  learn::ExemplarAnnotation& ex = exemplarFor(ctx.document.editLive(), ctx.frame);
  if (e.alt && mode_ == BrushMode::Paint) {
    picking_ = true;
    pick(ctx, e.pos);
    return;
  }
  if (layer_ == LayerKind::Regions && mode_ == BrushMode::Paint && ctx.document.project().labels.empty())
    return;  // nothing to paint with: the tools panel offers "Add a label"
  stroke_ = std::make_unique<BrushStroke>(ex, layer_, mode_, ctx.brush);
  ctx.document.setLiveEdit(true);
  drag(ctx, e);
}

void BrushTool::drag(ToolContext& ctx, const PointerEvent& e) {
  if (picking_) {
    pick(ctx, e.pos);
    return;
  }
  if (!stroke_) return;
  const PixelRect changed = stroke_->dabTo(exemplarFor(ctx.document.editLive(), ctx.frame), e.pos);
  if (!changed.empty()) ctx.document.touch({.frame = ctx.frame, .layer = layer_, .rect = changed});
}

void BrushTool::pick(ToolContext& ctx, glm::vec2 p) const {
  if (layer_ == LayerKind::Regions) {
    if (auto l = labelAt(ctx.document.project(), ctx.frame, p); l && ctx.currentLabel) *ctx.currentLabel = *l;
  } else if (layer_ == LayerKind::Color) {
    if (auto c = pickColor(*ctx.document.project().exemplar(ctx.frame), ctx.pickFallback, p)) ctx.brush.color = *c;
  }
}

void BrushTool::release(ToolContext& ctx, const PointerEvent& e) {
  if (picking_) {
    picking_ = false;
    return;
  }
  if (!stroke_) return;
  drag(ctx, e);
  learn::ExemplarAnnotation& ex = exemplarFor(ctx.document.editLive(), ctx.frame);
  std::unique_ptr<LayerPatch> patch = stroke_->finish(ex);
  stroke_.reset();
  if (patch)
    ctx.document.pushApplied(std::move(patch));
  else
    ctx.document.setLiveEdit(false);
}

void BrushTool::cancel(ToolContext& ctx) {
  picking_ = false;
  if (!stroke_) return;
  learn::ExemplarAnnotation& ex = exemplarFor(ctx.document.editLive(), ctx.frame);
  if (std::unique_ptr<LayerPatch> patch = stroke_->finish(ex)) {
    patch->revert(ctx.document.editLive());
    ctx.document.touch(patch->change());
  }
  stroke_.reset();
  ctx.document.setLiveEdit(false);
}

// ---- StrokeTool ----------------------------------------------------------------------------

void StrokeTool::press(ToolContext&, const PointerEvent& e) {
  points_ = {e.pos};
  last_ = e.pos;
}

void StrokeTool::drag(ToolContext&, const PointerEvent& e) {
  if (points_.empty()) return;
  last_ = e.pos;
  if (e.shift) {
    points_.erase(points_.begin() + 1, points_.end());
    points_.push_back(e.pos);
  } else if (glm::length(e.pos - points_.back()) >= kMinSpacing) {
    points_.push_back(e.pos);
  }
}

void StrokeTool::release(ToolContext& ctx, const PointerEvent& e) {
  if (points_.empty()) return;
  drag(ctx, e);
  std::vector<glm::vec2> pts = std::move(points_);
  points_.clear();
  // The release position ends the stroke even when it is nearer than the spacing.
  if (!e.shift && glm::length(e.pos - pts.back()) > 0.0f) {
    if (pts.size() > 1 && glm::length(e.pos - pts[pts.size() - 2]) < kMinSpacing)
      pts.back() = e.pos;
    else
      pts.push_back(e.pos);
  }
  float length = 0.0f;
  for (std::size_t i = 1; i < pts.size(); ++i) length += glm::length(pts[i] - pts[i - 1]);
  const learn::ExemplarAnnotation& ex = *ctx.document.project().exemplar(ctx.frame);
  if (length < kClickDistance) {
    if (ctx.selection) {
      const int hit = strokeAt(ex, pts.front());
      *ctx.selection = hit >= 0 ? std::vector<int>{hit} : std::vector<int>{};
    }
    return;
  }
  const double s = annotationScale(ex);
  learn::StrokeAnnotation stroke;
  stroke.width = double(ctx.brush.size) / s;
  for (glm::vec2 p : pts) stroke.points.emplace_back(double(p.x) / s, double(p.y) / s);
  const std::size_t index = ex.strokes.size();
  ctx.document.execute(StrokeEdit::insert(ctx.frame, index, std::move(stroke)));
  if (ctx.selection) *ctx.selection = {int(index)};
}

// ---- EyedropperTool ------------------------------------------------------------------------

void EyedropperTool::press(ToolContext& ctx, const PointerEvent& e) {
  down_ = true;
  if (auto c = pickColor(*ctx.document.project().exemplar(ctx.frame), ctx.pickFallback, e.pos)) ctx.brush.color = *c;
}

// ---- ToolBox -------------------------------------------------------------------------------

Tool& ToolBox::tool(ToolKind kind) {
  switch (kind) {
    case ToolKind::Brush: return brush;
    case ToolKind::Stroke: return stroke;
    case ToolKind::Eyedropper: return eyedropper;
    case ToolKind::Mask: return mask;
    case ToolKind::Region: return region;
    case ToolKind::Comb: return comb;
    case ToolKind::Select: return select;
    case ToolKind::Eraser:
      switch (eraseTarget) {
        case EraseTarget::Color: return eraseColor;
        case EraseTarget::Mask: return eraseMask;
        case EraseTarget::Regions: return eraseRegions;
        case EraseTarget::Strokes: return eraseStrokes;
      }
  }
  return brush;
}

void ToolBox::choose(ToolKind kind) {
  current = kind;
  if (kind == ToolKind::Brush) eraseTarget = EraseTarget::Color;
  if (kind == ToolKind::Mask) eraseTarget = EraseTarget::Mask;
  if (kind == ToolKind::Region) eraseTarget = EraseTarget::Regions;
  if (kind == ToolKind::Stroke || kind == ToolKind::Comb || kind == ToolKind::Select)
    eraseTarget = EraseTarget::Strokes;
}

bool deleteStrokes(Document& document, int frame, std::vector<int>* selection) {
  const learn::ExemplarAnnotation* e = document.project().exemplar(frame);
  if (!e || e->strokes.empty()) return false;
  std::vector<int> chosen;
  if (selection)
    for (int i : *selection)
      if (i >= 0 && i < int(e->strokes.size())) chosen.push_back(i);
  if (chosen.empty()) chosen = {int(e->strokes.size()) - 1};
  if (chosen.size() == 1) {
    document.execute(StrokeEdit::erase(document.project(), frame, std::size_t(chosen.front())));
  } else {
    std::vector<learn::StrokeAnnotation> after;
    for (std::size_t i = 0; i < e->strokes.size(); ++i)
      if (!std::binary_search(chosen.begin(), chosen.end(), int(i))) after.push_back(e->strokes[i]);
    document.execute(std::make_unique<StrokeListEdit>(frame, e->strokes, std::move(after),
                                                      fmt::format("delete {} strokes", chosen.size())));
  }
  if (selection) selection->clear();
  return true;
}

}  // namespace plume::ui
