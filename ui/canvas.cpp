#include "ui/canvas.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <glm/geometric.hpp>

namespace plume::ui {
namespace {

constexpr float kMinZoom = 1.0f / 32.0f, kMaxZoom = 64.0f;
constexpr ImGuiWindowFlags kCanvasFlags =
    kTiledWindow | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse;

ImVec2 im(glm::vec2 v) { return {v.x, v.y}; }
glm::vec2 gv(ImVec2 v) { return {v.x, v.y}; }

ImU32 alphaColor(ImU32 rgb, float alpha) {
  return (rgb & 0x00FFFFFFu) | (ImU32(std::clamp(alpha, 0.0f, 1.0f) * 255.0f + 0.5f) << IM_COL32_A_SHIFT);
}

/// A polyline of half width `hw` (screen pixels) as one triangle strip (no overlaps at the joins,
/// so a translucent fill stays even), its centre line, and an arrowhead at its end showing the
/// drawing direction.
void drawRibbon(ImDrawList* draw, const std::vector<glm::vec2>& in, float hw, ImU32 fill, ImU32 edge) {
  std::vector<glm::vec2> p;
  for (glm::vec2 q : in)
    if (p.empty() || glm::length(q - p.back()) > 0.01f) p.push_back(q);
  if (p.size() < 2) return;
  const int n = int(p.size());
  draw->PrimReserve((n - 1) * 6, n * 2);
  const ImVec2 uv = ImGui::GetFontTexUvWhitePixel();
  const auto base = ImDrawIdx(draw->_VtxCurrentIdx);
  for (int i = 0; i < n; ++i) {
    const glm::vec2 t = glm::normalize(p[std::size_t(std::min(i + 1, n - 1))] - p[std::size_t(std::max(i - 1, 0))]);
    const glm::vec2 nrm = glm::vec2(-t.y, t.x) * hw;
    draw->PrimWriteVtx(im(p[std::size_t(i)] + nrm), uv, fill);
    draw->PrimWriteVtx(im(p[std::size_t(i)] - nrm), uv, fill);
  }
  for (int i = 0; i + 1 < n; ++i) {
    const auto a = ImDrawIdx(base + 2 * i);
    draw->PrimWriteIdx(a);
    draw->PrimWriteIdx(ImDrawIdx(a + 1));
    draw->PrimWriteIdx(ImDrawIdx(a + 2));
    draw->PrimWriteIdx(ImDrawIdx(a + 1));
    draw->PrimWriteIdx(ImDrawIdx(a + 3));
    draw->PrimWriteIdx(ImDrawIdx(a + 2));
  }
  std::vector<ImVec2> line;
  for (glm::vec2 q : p) line.push_back(im(q));
  draw->AddPolyline(line.data(), int(line.size()), edge, 0, 1.5f);
  const glm::vec2 t = glm::normalize(p.back() - p[p.size() - 2]), nrm(-t.y, t.x);
  const float head = std::max(4.0f, 0.7f * hw);
  draw->AddTriangleFilled(im(p.back() + t * head), im(p.back() - t * head + nrm * head),
                          im(p.back() - t * head - nrm * head), edge);
}

std::vector<glm::vec2> screenPoints(const CanvasView& v, const learn::StrokeAnnotation& s, double scale) {
  std::vector<glm::vec2> out;
  for (const glm::dvec2& p : s.points) out.push_back(imageToScreen(v, glm::vec2(p * scale)));
  return out;
}

void drawStrokes(ImDrawList* draw, const CanvasView& v, const learn::ExemplarAnnotation& e, const EditorState& ed) {
  const double scale = annotationScale(e);
  const float a = ed.strokeLayer.opacity;
  for (std::size_t i = 0; i < e.strokes.size(); ++i) {
    const bool selected = std::binary_search(ed.selection.begin(), ed.selection.end(), int(i));
    const float hw = 0.5f * float(e.strokes[i].width * scale) * v.zoom;
    drawRibbon(draw, screenPoints(v, e.strokes[i], scale), hw,
               alphaColor(selected ? IM_COL32(255, 210, 60, 255) : IM_COL32(255, 255, 255, 255), 0.28f * a),
               alphaColor(selected ? IM_COL32(255, 210, 60, 255) : IM_COL32(20, 20, 20, 255), 0.9f * a));
  }
  const auto& live = ed.tools.stroke.points();
  if (live.size() >= 2) {
    std::vector<glm::vec2> pts;
    for (glm::vec2 p : live) pts.push_back(imageToScreen(v, p));
    drawRibbon(draw, pts, 0.5f * ed.brush.size * v.zoom, IM_COL32(120, 200, 255, 90), IM_COL32(120, 200, 255, 255));
  }
  if (auto band = ed.tools.select.band()) {
    const glm::vec2 a = imageToScreen(v, band->first), b = imageToScreen(v, band->second);
    draw->AddRectFilled(im(glm::min(a, b)), im(glm::max(a, b)), IM_COL32(120, 200, 255, 40));
    draw->AddRect(im(glm::min(a, b)), im(glm::max(a, b)), IM_COL32(120, 200, 255, 230), 0.0f, 0, 1.0f);
  }
}

/// Arrows along a basis field (x right, y up) on a grid of about 32 across.
void drawBasisArrows(ImDrawList* draw, const CanvasView& v, const features::FrameFeatures& f, const std::string& basis) {
  if (!f.has(basis + ".x") || !f.has(basis + ".y")) return;
  const auto& fx = f.channel(basis + ".x");
  const auto& fy = f.channel(basis + ".y");
  const int step = std::max(4, std::max(f.width, f.height) / 32);
  const std::vector<float>* mask = f.has("mask") ? &f.channel("mask") : nullptr;
  for (int y = step / 2; y < f.height; y += step)
    for (int x = step / 2; x < f.width; x += step) {
      const std::size_t i = std::size_t(y) * f.width + x;
      glm::vec2 d(fx[i], -fy[i]);
      const float len = glm::length(d);
      if (!(len > 1e-6f)) continue;
      d *= 0.45f * float(step) / len;
      const ImU32 c = mask && (*mask)[i] < 0.5f ? IM_COL32(200, 200, 200, 90) : IM_COL32(255, 255, 255, 230);
      const glm::vec2 a = imageToScreen(v, glm::vec2(x, y) - d), b = imageToScreen(v, glm::vec2(x, y) + d);
      draw->AddLine(im(a), im(b), c, 1.2f);
      const glm::vec2 t = glm::normalize(b - a), n(-t.y, t.x);
      const float h = std::min(6.0f, 0.35f * glm::length(b - a));
      draw->AddTriangleFilled(im(b), im(b - t * h + n * h * 0.5f), im(b - t * h - n * h * 0.5f), c);
    }
}

/// The colour map's legend: a gradient bar with its range, bottom right of the canvas.
void drawLegend(ImDrawList* draw, const CanvasView& v, const FeatureView& view) {
  if (!view.range) return;
  const glm::vec2 size(180, 12);
  const glm::vec2 p1 = v.canvasMax - glm::vec2(14, 30), p0 = p1 - size;
  draw->AddRectFilled(im(p0 - glm::vec2(8, 22)), im(p1 + glm::vec2(8, 22)), IM_COL32(0, 0, 0, 170), 4.0f);
  constexpr int kSteps = 32;
  for (int i = 0; i < kSteps; ++i) {
    const glm::dvec3 c = features::colorMapColor(view.range->map, (i + 0.5) / kSteps);
    const float x0 = p0.x + size.x * float(i) / kSteps, x1 = p0.x + size.x * float(i + 1) / kSteps;
    draw->AddRectFilled({x0, p0.y}, {x1, p1.y}, IM_COL32(int(c.r * 255), int(c.g * 255), int(c.b * 255), 255));
  }
  const std::string lo = fmt::format("{:.3g}", view.range->lo), hi = fmt::format("{:.3g}", view.range->hi);
  draw->AddText(im(p0 + glm::vec2(0, 14)), IM_COL32(230, 230, 230, 255), lo.c_str());
  const float hiWidth = ImGui::CalcTextSize(hi.c_str()).x;
  draw->AddText({p1.x - hiWidth, p0.y + 14}, IM_COL32(230, 230, 230, 255), hi.c_str());
  draw->AddText(im(p0 - glm::vec2(0, 18)), IM_COL32(230, 230, 230, 255), view.name.c_str());
}

/// Wheel zoom, middle or Space + left drag pan, while the canvas is hovered or being dragged.
void navigate(EditorState& ed, int w, int h, bool hovered) {
  ImGuiIO& io = ImGui::GetIO();
  CanvasView& v = ed.canvas;
  if (hovered && io.MouseWheel != 0.0f)
    zoomCanvas(v, std::pow(1.25f, io.MouseWheel), gv(io.MousePos), w, h);
  const bool spaceDrag = ImGui::IsKeyDown(ImGui::GetKeyIndex(ImGuiKey_Space)) && ImGui::IsMouseDown(0);
  if ((hovered && (ImGui::IsMouseClicked(2) || (spaceDrag && ImGui::IsMouseClicked(0)))) ) v.panning = true;
  if (v.panning) {
    if (ImGui::IsMouseDown(2) || spaceDrag) {
      v.pan += gv(io.MouseDelta);
    } else {
      v.panning = false;
    }
  }
}

/// Mouse buttons on the canvas to the current tool.
bool routeToTool(EditorState& ed, Document& doc, const CanvasContent& c, bool hovered) {
  ImGuiIO& io = ImGui::GetIO();
  Tool& tool = ed.tools.currentTool();
  ToolContext ctx{.document = doc,
                  .frame = c.frame,
                  .brush = ed.brush,
                  .pickFallback = c.pickFallback,
                  .selection = &ed.selection,
                  .currentLabel = &ed.currentLabel};
  const PointerEvent e{.pos = screenToImage(ed.canvas, gv(io.MousePos)), .shift = io.KeyShift, .alt = io.KeyAlt};
  const std::uint64_t before = doc.revision();
  if (!tool.active()) {
    if (hovered && !ed.canvas.panning && ImGui::IsMouseClicked(0)) tool.press(ctx, e);
  } else if (ImGui::IsMouseReleased(0) || !ImGui::IsMouseDown(0)) {
    tool.release(ctx, e);
  } else if (io.MouseDelta.x != 0.0f || io.MouseDelta.y != 0.0f) {
    tool.drag(ctx, e);
  }
  return doc.revision() != before;
}

/// A crosshair for the pointing tools, the brush's circle for the others (in the label's colour
/// for the region brush; the inner circle where a soft brush starts to fall off).
void drawCursor(ImDrawList* draw, const EditorState& ed) {
  const ToolKind k = ed.tools.current;
  const glm::vec2 m = gv(ImGui::GetIO().MousePos);
  if (k == ToolKind::Eyedropper || k == ToolKind::Select) {
    for (const auto& [c, w] : {std::pair{IM_COL32(0, 0, 0, 200), 3.0f}, std::pair{IM_COL32(255, 255, 255, 230), 1.0f}}) {
      draw->AddLine(im(m - glm::vec2(7, 0)), im(m + glm::vec2(8, 0)), c, w);
      draw->AddLine(im(m - glm::vec2(0, 7)), im(m + glm::vec2(0, 8)), c, w);
    }
    return;
  }
  const float r = 0.5f * ed.brush.size * ed.canvas.zoom;
  const glm::vec3 lc = ed.brush.labelColor;
  const ImU32 ring = k == ToolKind::Region ? IM_COL32(int(lc.r * 255), int(lc.g * 255), int(lc.b * 255), 255)
                                           : IM_COL32(255, 255, 255, 230);
  draw->AddCircle(im(m), r, IM_COL32(0, 0, 0, 200), 48, 2.5f);
  draw->AddCircle(im(m), r, ring, 48, k == ToolKind::Region ? 2.0f : 1.0f);
  const EraseTarget t = ed.tools.eraseTarget;
  const bool soft = k == ToolKind::Brush || k == ToolKind::Mask ||
                    (k == ToolKind::Eraser && (t == EraseTarget::Color || t == EraseTarget::Mask));
  if (ed.brush.hardness < 1.0f && soft)
    draw->AddCircle(im(m), r * ed.brush.hardness, IM_COL32(255, 255, 255, 90), 48, 1.0f);
}

}  // namespace

glm::vec2 imageToScreen(const CanvasView& v, glm::vec2 p) { return v.imageOrigin + (p + 0.5f) * v.zoom; }
glm::vec2 screenToImage(const CanvasView& v, glm::vec2 s) { return (s - v.imageOrigin) / v.zoom - 0.5f; }

void layoutCanvas(CanvasView& v, glm::vec2 canvasMin, glm::vec2 canvasMax, int w, int h) {
  v.canvasMin = canvasMin;
  v.canvasMax = canvasMax;
  const glm::vec2 size = canvasMax - canvasMin;
  if (w <= 0 || h <= 0) return;
  if (v.fitRequested) {
    v.zoom = std::clamp(0.96f * std::min(size.x / float(w), size.y / float(h)), kMinZoom, kMaxZoom);
    v.pan = glm::vec2(0.0f);
    v.fitRequested = false;
  }
  if (v.oneToOneRequested) {
    v.zoom = 1.0f;
    v.pan = glm::vec2(0.0f);
    v.oneToOneRequested = false;
  }
  const glm::vec2 centre = 0.5f * (canvasMin + canvasMax);
  v.imageOrigin = glm::floor(centre + v.pan - 0.5f * v.zoom * glm::vec2(w, h));
}

void zoomCanvas(CanvasView& v, float factor, glm::vec2 about, int w, int h) {
  const float zoom = std::clamp(v.zoom * factor, kMinZoom, kMaxZoom);
  const glm::vec2 u = (about - v.imageOrigin) / v.zoom;  // image point under `about`
  const glm::vec2 origin = about - u * zoom;
  const glm::vec2 centre = 0.5f * (v.canvasMin + v.canvasMax);
  v.pan = origin - centre + 0.5f * zoom * glm::vec2(w, h);
  v.zoom = zoom;
  v.imageOrigin = origin;
}

namespace {

/// A painted preview in [p0, p1], with a frame (orange: `stale`) and its note; hatched while it
/// is not painted yet.
void drawPreview(ImDrawList* draw, ImTextureID texture, bool stale, const std::string& note, ImVec2 p0, ImVec2 p1) {
  draw->AddRectFilled(p0, p1, IM_COL32(250, 248, 242, 255));  // the paper
  if (texture) draw->AddImage(texture, p0, p1);
  if (!texture)
    for (float x = p0.x - (p1.y - p0.y); x < p1.x; x += 24.0f)
      draw->AddLine({std::max(p0.x, x), p0.y + std::max(0.0f, p0.x - x)},
                    {std::min(p1.x, x + (p1.y - p0.y)), p0.y + std::min(p1.y - p0.y, p1.x - x)},
                    IM_COL32(200, 200, 200, 255));
  draw->AddRect(ImVec2(p0.x - 1, p0.y - 1), ImVec2(p1.x + 1, p1.y + 1),
                stale ? IM_COL32(230, 160, 60, 255) : IM_COL32(90, 90, 100, 255), 0.0f, 0, stale ? 2.0f : 1.0f);
  if (!note.empty()) {
    const ImVec2 ts = ImGui::CalcTextSize(note.c_str());
    draw->AddRectFilled({p0.x, p1.y - ts.y - 6}, {p0.x + ts.x + 10, p1.y}, IM_COL32(0, 0, 0, 170));
    draw->AddText({p0.x + 5, p1.y - ts.y - 3}, IM_COL32(235, 235, 235, 255), note.c_str());
  }
}

void drawPreview(ImDrawList* draw, const CanvasContent& c, ImVec2 p0, ImVec2 p1) {
  drawPreview(draw, c.previewTexture, c.previewStale, c.previewNote, p0, p1);
}

}  // namespace

bool drawCanvasPanel(const CanvasContent& c, EditorState& ed, Document* doc, const PanelRect& rect) {
  placeWindow(rect);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  const bool open = ImGui::Begin("Canvas", nullptr, kCanvasFlags);
  ImGui::PopStyleVar();
  if (!open) {
    ImGui::End();
    return false;
  }
  const glm::vec2 cmin = gv(ImGui::GetCursorScreenPos());
  const glm::vec2 avail = glm::max(gv(ImGui::GetContentRegionAvail()), glm::vec2(1.0f));
  ImGui::InvisibleButton("##canvas", im(avail), ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(im(cmin), im(cmin + avail), IM_COL32(38, 38, 42, 255));
  const bool previewOn = ed.preview != PreviewMode::Off;
  if (!c.exemplar && !(previewOn && c.frameWidth > 0)) {
    const char* msg = c.message.empty() ? "No exemplar frame selected" : c.message.c_str();
    const ImVec2 ts = ImGui::CalcTextSize(msg);
    draw->AddText(im(cmin + 0.5f * avail - 0.5f * gv(ts)), IM_COL32(200, 200, 200, 255), msg);
    ed.hoverPixel.reset();
    ImGui::End();
    return false;
  }
  const int w = c.exemplar ? c.exemplar->width : c.frameWidth, h = c.exemplar ? c.exemplar->height : c.frameHeight;
  // Side by side (and A | B), the canvas lays out two pictures as one, with a gap.
  const bool compare = ed.preview == PreviewMode::Compare;
  const bool sideBySide = (c.exemplar && ed.preview == PreviewMode::SideBySide) || compare;
  const int gap = std::max(8, w / 40), layoutWidth = sideBySide ? 2 * w + gap : w;
  layoutCanvas(ed.canvas, cmin, cmin + avail, layoutWidth, h);
  navigate(ed, layoutWidth, h, hovered);
  layoutCanvas(ed.canvas, cmin, cmin + avail, layoutWidth, h);
  const CanvasView& v = ed.canvas;
  const ImVec2 p0 = im(v.imageOrigin), p1 = im(v.imageOrigin + v.zoom * glm::vec2(w, h));
  draw->PushClipRect(im(cmin), im(cmin + avail), true);
  if (compare) {  // A (the kept snapshot) | B (the current style)
    drawPreview(draw, c.snapshotTexture, false, c.snapshotNote, p0, p1);
    const glm::vec2 q0 = v.imageOrigin + v.zoom * glm::vec2(float(w + gap), 0.0f);
    drawPreview(draw, c, im(q0), im(q0 + v.zoom * glm::vec2(w, h)));
    draw->PopClipRect();
    ed.hoverPixel.reset();
    ImGui::End();
    return false;
  }
  if (!c.exemplar || ed.preview == PreviewMode::Painted) {  // the painted frame alone
    drawPreview(draw, c, p0, p1);
    draw->PopClipRect();
    ed.hoverPixel.reset();
    ImGui::End();
    return false;
  }
  if (sideBySide) {
    const glm::vec2 q0 = v.imageOrigin + v.zoom * glm::vec2(float(w + gap), 0.0f);
    drawPreview(draw, c, im(q0), im(q0 + v.zoom * glm::vec2(w, h)));
  }
  draw->AddRectFilled(p0, p1, IM_COL32(0, 0, 0, 255));
  const bool arrows = c.view && c.view->kind == ViewKind::Basis && ed.basisDisplay == BasisDisplay::Arrows;
  if (ed.featureLayer.visible && c.viewTexture)  // under arrows, the line-integral view dimmed
    draw->AddImage(c.viewTexture, p0, p1, {0, 0}, {1, 1},
                   alphaColor(IM_COL32_WHITE, ed.featureLayer.opacity * (arrows ? 0.35f : 1.0f)));
  if (ed.colorLayer.visible && c.colorTexture)
    draw->AddImage(c.colorTexture, p0, p1, {0, 0}, {1, 1}, alphaColor(IM_COL32_WHITE, ed.colorLayer.opacity));
  if (ed.regionLayer.visible && c.regionsTexture)
    draw->AddImage(c.regionsTexture, p0, p1, {0, 0}, {1, 1}, alphaColor(IM_COL32_WHITE, ed.regionLayer.opacity));
  if (ed.maskLayer.visible && c.maskTexture)
    draw->AddImage(c.maskTexture, p0, p1, {0, 0}, {1, 1}, alphaColor(IM_COL32_WHITE, ed.maskLayer.opacity));
  if (arrows && ed.featureLayer.visible && c.features) drawBasisArrows(draw, v, *c.features, c.view->name);
  if (ed.strokeLayer.visible) drawStrokes(draw, v, *c.exemplar, ed);
  draw->AddRect(ImVec2(p0.x - 1, p0.y - 1), ImVec2(p1.x + 1, p1.y + 1), IM_COL32(90, 90, 100, 255));
  if (hovered && !v.panning) drawCursor(draw, ed);
  draw->PopClipRect();
  if (c.view && ed.featureLayer.visible) drawLegend(draw, v, *c.view);

  bool changed = false;
  if (doc && !v.panning) changed = routeToTool(ed, *doc, c, hovered);
  const glm::vec2 p = screenToImage(v, gv(ImGui::GetIO().MousePos));
  const glm::ivec2 px(int(std::lround(p.x)), int(std::lround(p.y)));
  if (hovered && px.x >= 0 && px.y >= 0 && px.x < w && px.y < h)
    ed.hoverPixel = px;
  else
    ed.hoverPixel.reset();
  ImGui::End();
  return changed;
}

}  // namespace plume::ui
