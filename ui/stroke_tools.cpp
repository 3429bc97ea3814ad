// The tools that edit annotation strokes as a group (declared in ui/tools.h): the comb, select and
// move, the stroke eraser, and the selection's width. Each drag edits the frame's stroke list live
// and ends as one StrokeListEdit.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "ui/tools.h"

namespace plume::ui {
namespace {

/// The distance from p to the polyline of `s` (annotation coordinates times `scale`).
float distanceToStroke(const learn::StrokeAnnotation& s, double scale, glm::vec2 p) {
  float best = std::numeric_limits<float>::max();
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    const glm::vec2 a = glm::vec2(s.points[k] * scale);
    if (k + 1 == s.points.size()) {
      best = std::min(best, glm::length(p - a));
      break;
    }
    const glm::vec2 b = glm::vec2(s.points[k + 1] * scale), d = b - a;
    const float len2 = glm::dot(d, d);
    const float t = len2 > 0.0f ? std::clamp(glm::dot(p - a, d) / len2, 0.0f, 1.0f) : 0.0f;
    best = std::min(best, glm::length(p - (a + t * d)));
  }
  return best;
}

/// Rotates the stroke's vertices by `angle` (radians, y down) about their centroid.
void rotateStroke(learn::StrokeAnnotation& s, double angle) {
  glm::dvec2 c(0.0);
  for (const glm::dvec2& p : s.points) c += p;
  c /= double(s.points.size());
  const double cs = std::cos(angle), sn = std::sin(angle);
  for (glm::dvec2& p : s.points) {
    const glm::dvec2 d = p - c;
    p = c + glm::dvec2(cs * d.x - sn * d.y, sn * d.x + cs * d.y);
  }
}

bool sameStrokes(const std::vector<learn::StrokeAnnotation>& a, const std::vector<learn::StrokeAnnotation>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](const auto& x, const auto& y) {
           return x.width == y.width && x.points == y.points;
         });
}

/// Starts a live edit of the frame's strokes, returning them as they were. The project is
/// touched (and retraining asked for) only once setStrokes() changes something.
std::vector<learn::StrokeAnnotation> beginLive(ToolContext& ctx) {
  ctx.document.setLiveEdit(true);
  return ctx.document.project().exemplar(ctx.frame)->strokes;
}

/// Ends a live edit: records the change as one command, or nothing when the strokes are as before.
void endLive(ToolContext& ctx, std::vector<learn::StrokeAnnotation> before, const std::string& label) {
  const auto& now = ctx.document.project().exemplar(ctx.frame)->strokes;
  if (sameStrokes(now, before)) {
    ctx.document.setLiveEdit(false);
    return;
  }
  ctx.document.pushApplied(std::make_unique<StrokeListEdit>(ctx.frame, std::move(before), now, label));
}

/// Sets the frame's strokes during a live edit (nothing when they are the same).
void setStrokes(ToolContext& ctx, std::vector<learn::StrokeAnnotation> strokes) {
  if (sameStrokes(ctx.document.project().exemplar(ctx.frame)->strokes, strokes)) return;
  exemplarFor(ctx.document.editLive(), ctx.frame).strokes = std::move(strokes);
  ctx.document.touch({.frame = ctx.frame, .strokes = true});
}

/// Puts `before` back after an abandoned live edit.
void abandonLive(ToolContext& ctx, std::vector<learn::StrokeAnnotation> before) {
  setStrokes(ctx, std::move(before));
  ctx.document.setLiveEdit(false);
}

bool selected(const std::vector<int>* selection, int i) {
  return selection && std::binary_search(selection->begin(), selection->end(), i);
}

}  // namespace

std::vector<learn::StrokeAnnotation> combStrokes(std::vector<learn::StrokeAnnotation> strokes, double scale,
                                                 glm::vec2 from, glm::vec2 to, float radius, float strength) {
  const glm::vec2 d = to - from;
  const float len = glm::length(d);
  if (!(len > 0.0f) || radius <= 0.0f) return strokes;
  const double target = std::atan2(double(d.y), double(d.x));
  // A drag as long as the radius turns a stroke under the centre by `strength` of the way.
  const float share = std::clamp(strength, 0.0f, 1.0f) * std::min(1.0f, len / radius);
  for (learn::StrokeAnnotation& s : strokes) {
    if (s.points.size() < 2) continue;
    const float dist = distanceToStroke(s, scale, to);
    if (dist >= radius) continue;
    const float u = 1.0f - (dist / radius) * (dist / radius);
    const glm::dvec2 chord = s.points.back() - s.points.front();
    if (glm::length(chord) <= 0.0) continue;
    double turn = target - std::atan2(chord.y, chord.x);
    turn = std::remainder(turn, 2.0 * M_PI);  // in [−π, π]
    rotateStroke(s, turn * double(share * u * u));
  }
  return strokes;
}

std::vector<int> strokesInRect(const learn::ExemplarAnnotation& e, glm::vec2 a, glm::vec2 b) {
  const glm::vec2 lo = glm::min(a, b), hi = glm::max(a, b);
  const double scale = annotationScale(e);
  std::vector<int> out;
  for (std::size_t i = 0; i < e.strokes.size(); ++i)
    for (const glm::dvec2& p : e.strokes[i].points) {
      const glm::vec2 q(p * scale);
      if (q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y) {
        out.push_back(int(i));
        break;
      }
    }
  return out;
}

float selectionWidth(const learn::ExemplarAnnotation& e, const std::vector<int>& selection) {
  double sum = 0.0;
  int n = 0;
  for (int i : selection)
    if (i >= 0 && i < int(e.strokes.size())) sum += e.strokes[std::size_t(i)].width, ++n;
  return n ? float(sum / n * annotationScale(e)) : 0.0f;
}

bool setSelectionWidth(Document& document, int frame, const std::vector<int>& selection, float widthPixels) {
  const learn::ExemplarAnnotation* e = document.project().exemplar(frame);
  if (!e || !(widthPixels > 0.0f)) return false;
  std::vector<learn::StrokeAnnotation> after = e->strokes;
  const double w = double(widthPixels) / annotationScale(*e);
  bool changed = false;
  for (int i : selection)
    if (i >= 0 && i < int(after.size()) && after[std::size_t(i)].width != w) {
      after[std::size_t(i)].width = w;
      changed = true;
    }
  if (!changed) return false;
  document.execute(std::make_unique<StrokeListEdit>(frame, e->strokes, std::move(after),
                                                    fmt::format("stroke width {:.1f} px", widthPixels)));
  return true;
}

// ---- StrokeListTool, CombTool -------------------------------------------------------------

void CombTool::press(ToolContext& ctx, const PointerEvent& e) {
  before_ = beginLive(ctx);
  last_ = e.pos;
}

void CombTool::drag(ToolContext& ctx, const PointerEvent& e) {
  if (!before_ || glm::length(e.pos - last_) < 1.0f) return;
  const learn::ExemplarAnnotation& ex = *ctx.document.project().exemplar(ctx.frame);
  setStrokes(ctx, combStrokes(ex.strokes, annotationScale(ex), last_, e.pos, 0.5f * ctx.brush.size, ctx.brush.opacity));
  last_ = e.pos;
}

void CombTool::release(ToolContext& ctx, const PointerEvent& e) {
  if (!before_) return;
  drag(ctx, e);
  endLive(ctx, std::move(*before_), "comb strokes");
  before_.reset();
}

void StrokeListTool::cancel(ToolContext& ctx) {
  if (before_) abandonLive(ctx, std::move(*before_));
  before_.reset();
}

// ---- SelectTool ----------------------------------------------------------------------------

void SelectTool::press(ToolContext& ctx, const PointerEvent& e) {
  const learn::ExemplarAnnotation& ex = *ctx.document.project().exemplar(ctx.frame);
  start_ = last_ = e.pos;
  shift_ = e.shift;
  std::vector<int> none;
  std::vector<int>& sel = ctx.selection ? *ctx.selection : none;
  const int hit = strokeAt(ex, e.pos);
  if (hit < 0) {
    mode_ = Mode::Band;
    bandBase_ = shift_ ? sel : std::vector<int>{};
    if (!shift_) sel.clear();
    return;
  }
  if (shift_) {  // toggle the stroke, no move
    auto it = std::lower_bound(sel.begin(), sel.end(), hit);
    if (it != sel.end() && *it == hit)
      sel.erase(it);
    else
      sel.insert(it, hit);
    mode_ = Mode::Band;  // a drag from here bands (adds)
    bandBase_ = sel;
    return;
  }
  if (!selected(&sel, hit)) sel = {hit};
  hit_ = hit;
  mode_ = Mode::Move;
  moving_ = false;
  before_ = ctx.document.project().exemplar(ctx.frame)->strokes;
}

void SelectTool::drag(ToolContext& ctx, const PointerEvent& e) {
  last_ = e.pos;
  if (mode_ == Mode::Band) {
    if (!ctx.selection) return;
    std::vector<int> sel = bandBase_;
    if (glm::length(last_ - start_) >= StrokeTool::kClickDistance) {
      const std::vector<int> in = strokesInRect(*ctx.document.project().exemplar(ctx.frame), start_, last_);
      sel.insert(sel.end(), in.begin(), in.end());
      std::sort(sel.begin(), sel.end());
      sel.erase(std::unique(sel.begin(), sel.end()), sel.end());
    }
    *ctx.selection = std::move(sel);
    return;
  }
  if (mode_ != Mode::Move) return;
  if (!moving_) {  // a move starts once the pointer has left the click distance
    if (glm::length(last_ - start_) < StrokeTool::kClickDistance) return;
    moving_ = true;
    ctx.document.setLiveEdit(true);
  }
  const double scale = annotationScale(*ctx.document.project().exemplar(ctx.frame));
  const glm::dvec2 delta = glm::dvec2(last_ - start_) / scale;
  std::vector<learn::StrokeAnnotation> moved = before_;
  for (std::size_t i = 0; i < moved.size(); ++i)
    if (selected(ctx.selection, int(i)))
      for (glm::dvec2& p : moved[i].points) p += delta;
  setStrokes(ctx, std::move(moved));
}

void SelectTool::release(ToolContext& ctx, const PointerEvent& e) {
  drag(ctx, e);
  if (mode_ == Mode::Move && !moving_) {  // a click on a stroke of a larger selection: that stroke alone
    if (ctx.selection) *ctx.selection = {hit_};
  } else if (mode_ == Mode::Move) {
    const std::size_t n = ctx.selection ? ctx.selection->size() : 0;
    endLive(ctx, std::move(before_), fmt::format("move {} stroke{}", n, n == 1 ? "" : "s"));
  }
  before_.clear();
  bandBase_.clear();
  mode_ = Mode::Idle;
}

void SelectTool::cancel(ToolContext& ctx) {
  if (mode_ == Mode::Move && moving_) abandonLive(ctx, std::move(before_));
  before_.clear();
  mode_ = Mode::Idle;
}

std::optional<std::pair<glm::vec2, glm::vec2>> SelectTool::band() const {
  if (mode_ != Mode::Band || glm::length(last_ - start_) < StrokeTool::kClickDistance) return std::nullopt;
  return std::make_pair(start_, last_);
}

// ---- StrokeEraserTool ----------------------------------------------------------------------

void StrokeEraserTool::press(ToolContext& ctx, const PointerEvent& e) {
  before_ = beginLive(ctx);
  if (ctx.selection) ctx.selection->clear();
  drag(ctx, e);
}

void StrokeEraserTool::drag(ToolContext& ctx, const PointerEvent& e) {
  if (!before_) return;
  const learn::ExemplarAnnotation& ex = *ctx.document.project().exemplar(ctx.frame);
  const double scale = annotationScale(ex);
  std::vector<learn::StrokeAnnotation> kept;
  for (const learn::StrokeAnnotation& s : ex.strokes)
    if (distanceToStroke(s, scale, e.pos) > 0.5f * ctx.brush.size + 0.5f * float(s.width * scale)) kept.push_back(s);
  if (kept.size() != ex.strokes.size()) setStrokes(ctx, std::move(kept));
}

void StrokeEraserTool::release(ToolContext& ctx, const PointerEvent& e) {
  if (!before_) return;
  drag(ctx, e);
  const std::size_t n = before_->size() - ctx.document.project().exemplar(ctx.frame)->strokes.size();
  endLive(ctx, std::move(*before_), fmt::format("erase {} stroke{}", n, n == 1 ? "" : "s"));
  before_.reset();
}

}  // namespace plume::ui
