#pragma once
/// Tools turn pointer events on an exemplar's canvas into commands on the Document: the colour,
/// mask and region-label brushes and the eraser of every layer (BrushStroke, live, one
/// LayerPatch per drag), the annotation-stroke tool (a directed polyline whose path gives the
/// stroke's length and orientation and whose width is the brush size), the eyedropper, and the
/// stroke tools of ui/stroke_tools.h (comb, select and move, stroke eraser). They never see the
/// window: the canvas panel, a replay or a test feeds them PointerEvents in layer pixels.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "ui/brush.h"
#include "ui/document.h"

namespace plume::ui {

enum class ToolKind { Brush, Stroke, Eraser, Eyedropper, Mask, Region, Comb, Select };
/// Every tool, in the order the tools panel lists them.
inline constexpr ToolKind kAllTools[] = {ToolKind::Brush,  ToolKind::Mask, ToolKind::Region, ToolKind::Eraser,
                                         ToolKind::Stroke, ToolKind::Comb, ToolKind::Select, ToolKind::Eyedropper};
const char* toolName(ToolKind kind);
/// The tool's shortcut key as a letter: B, M, R, E, S, C, V, I.
char toolShortcut(ToolKind kind);
/// The name replays use: brush, mask, region, eraser, stroke, comb, select, eyedropper.
const char* toolId(ToolKind kind);

/// What the eraser erases: a painted layer, or the strokes it passes over.
enum class EraseTarget { Color, Mask, Regions, Strokes };
const char* eraseTargetName(EraseTarget target);  ///< colour, mask, regions, strokes

/// A pointer event in layer pixels (pixel centres at integers, x right, y down).
struct PointerEvent {
  glm::vec2 pos{0.0f};
  bool shift = false;  ///< stroke tool: constrain to a straight line
  bool alt = false;    ///< brush: pick the colour instead of painting
};

/// What tools read and edit besides the document.
struct ToolContext {
  Document& document;
  int frame;             ///< the exemplar frame the canvas shows
  BrushSettings& brush;  ///< size, hardness, opacity, colours
  /// Where the eyedropper picks when the colour layer is transparent there (the intensity
  /// view, RGB sRGB in [0, 1]); may be null.
  const Image* pickFallback = nullptr;
  /// The selected strokes: indices into the frame's strokes, ascending; may be null.
  std::vector<int>* selection = nullptr;
  int* currentLabel = nullptr;  ///< the region brush's label (Alt picks it); may be null
};

/// Converts between layer pixels and the normalised annotation coordinates of
/// learn::StrokeAnnotation (divided by max(W, H) − 1).
double annotationScale(const learn::ExemplarAnnotation& exemplar);

/// The colour under `p`: the painted colour layer where it is at least half opaque, else the
/// fallback image, else nothing.
std::optional<glm::vec3> pickColor(const learn::ExemplarAnnotation& exemplar, const Image* fallback, glm::vec2 p);

/// The stroke of `exemplar` nearest to `p` within its half width plus `slack` pixels, or −1.
int strokeAt(const learn::ExemplarAnnotation& exemplar, glm::vec2 p, float slack = 4.0f);

class Tool {
 public:
  virtual ~Tool() = default;
  virtual void press(ToolContext& ctx, const PointerEvent& e) = 0;
  virtual void drag(ToolContext& ctx, const PointerEvent& e) = 0;
  virtual void release(ToolContext& ctx, const PointerEvent& e) = 0;
  /// Abandons a drag in progress, reverting what it did live.
  virtual void cancel(ToolContext& ctx) { (void)ctx; }
  virtual bool active() const = 0;  ///< between press and release
};

/// A brush (BrushMode::Paint) or eraser (Erase) on one layer. Alt picks instead of painting: the
/// colour (colour brush), the label under the pointer (region brush).
class BrushTool final : public Tool {
 public:
  explicit BrushTool(BrushMode mode, LayerKind layer = LayerKind::Color) : mode_(mode), layer_(layer) {}
  void press(ToolContext& ctx, const PointerEvent& e) override;
  void drag(ToolContext& ctx, const PointerEvent& e) override;
  void release(ToolContext& ctx, const PointerEvent& e) override;
  void cancel(ToolContext& ctx) override;
  bool active() const override { return stroke_ != nullptr || picking_; }

 private:
  void pick(ToolContext& ctx, glm::vec2 p) const;
  BrushMode mode_;
  LayerKind layer_;
  std::unique_ptr<BrushStroke> stroke_;
  bool picking_ = false;
};

/// Draws a directed annotation stroke. A click without a drag selects the stroke under it.
/// The drawn stroke ends up selected.
class StrokeTool final : public Tool {
 public:
  /// Vertices closer than this to the previous one are not recorded, pixels.
  static constexpr float kMinSpacing = 2.0f;
  /// A press and release closer than this is a click, pixels.
  static constexpr float kClickDistance = 3.0f;

  void press(ToolContext& ctx, const PointerEvent& e) override;
  void drag(ToolContext& ctx, const PointerEvent& e) override;
  void release(ToolContext& ctx, const PointerEvent& e) override;
  void cancel(ToolContext& ctx) override { (void)ctx, points_.clear(); }
  bool active() const override { return !points_.empty(); }
  /// The stroke being drawn, layer pixels (empty when none).
  const std::vector<glm::vec2>& points() const { return points_; }

 private:
  std::vector<glm::vec2> points_;
  glm::vec2 last_{0.0f};
};

/// Picks the colour under the pointer into the brush's primary colour.
class EyedropperTool final : public Tool {
 public:
  void press(ToolContext& ctx, const PointerEvent& e) override;
  void drag(ToolContext& ctx, const PointerEvent& e) override { press(ctx, e); }
  void release(ToolContext& ctx, const PointerEvent& e) override {
    press(ctx, e);
    down_ = false;
  }
  bool active() const override { return down_; }

 private:
  bool down_ = false;
};

// ---- Stroke tools (ui/stroke_tools.cpp) ------------------------------------------------------

/// A tool that edits the frame's stroke list live during a drag and ends it as one
/// StrokeListEdit (nothing when the strokes did not change); cancel() puts them back.
class StrokeListTool : public Tool {
 public:
  void cancel(ToolContext& ctx) override;
  bool active() const override { return before_.has_value(); }

 protected:
  std::optional<std::vector<learn::StrokeAnnotation>> before_;  ///< the strokes before the drag
};

/// Turns the strokes near a drag towards the drag's direction: each stroke within the brush
/// radius of the pointer rotates rigidly about its centre by a share of the angle between its
/// chord (first to last vertex) and the drag, the share growing with the drag's length and the
/// brush opacity and falling off smoothly to 0 at the radius. One undo step per drag.
class CombTool final : public StrokeListTool {
 public:
  void press(ToolContext& ctx, const PointerEvent& e) override;
  void drag(ToolContext& ctx, const PointerEvent& e) override;
  void release(ToolContext& ctx, const PointerEvent& e) override;

 private:
  glm::vec2 last_{0.0f};
};

/// Selects strokes and moves them. A click selects the stroke under it alone (Shift: adds or
/// removes it); a drag from a selected stroke moves the selection; a drag from empty canvas selects the
/// strokes with a vertex inside the rectangle (Shift: adds to the selection).
class SelectTool final : public Tool {
 public:
  void press(ToolContext& ctx, const PointerEvent& e) override;
  void drag(ToolContext& ctx, const PointerEvent& e) override;
  void release(ToolContext& ctx, const PointerEvent& e) override;
  void cancel(ToolContext& ctx) override;
  bool active() const override { return mode_ != Mode::Idle; }
  /// The rubber band being dragged, layer pixels (nothing when not banding).
  std::optional<std::pair<glm::vec2, glm::vec2>> band() const;

 private:
  enum class Mode { Idle, Move, Band };
  Mode mode_ = Mode::Idle;
  glm::vec2 start_{0.0f}, last_{0.0f};
  bool shift_ = false;
  int hit_ = -1;         ///< the stroke a move started on
  bool moving_ = false;  ///< the move has left the click distance
  std::vector<learn::StrokeAnnotation> before_;
  std::vector<int> bandBase_;  ///< the selection a Shift band adds to
};

/// Deletes the strokes the brush passes over (within half the brush size of the pointer). One
/// undo step per drag.
class StrokeEraserTool final : public StrokeListTool {
 public:
  void press(ToolContext& ctx, const PointerEvent& e) override;
  void drag(ToolContext& ctx, const PointerEvent& e) override;
  void release(ToolContext& ctx, const PointerEvent& e) override;
};

/// The comb's effect of one drag segment `from` → `to` (layer pixels) with radius and strength
/// (0–1) on strokes in annotation coordinates of scale `scale` (annotationScale).
std::vector<learn::StrokeAnnotation> combStrokes(std::vector<learn::StrokeAnnotation> strokes, double scale,
                                                 glm::vec2 from, glm::vec2 to, float radius, float strength);
/// Indices of the strokes with a vertex inside the rectangle spanned by a and b (layer pixels).
std::vector<int> strokesInRect(const learn::ExemplarAnnotation& exemplar, glm::vec2 a, glm::vec2 b);
/// The mean width of the selected strokes in layer pixels (0 when none is selected).
float selectionWidth(const learn::ExemplarAnnotation& exemplar, const std::vector<int>& selection);
/// Sets the width of the selected strokes to `widthPixels` (one undo step); false when nothing
/// is selected or nothing changes.
bool setSelectionWidth(Document& document, int frame, const std::vector<int>& selection, float widthPixels);

/// One of each tool and which is current. The eraser erases `eraseTarget`, which follows the
/// painting tool chosen last (choose() sets it) and the tools panel's choice.
struct ToolBox {
  ToolKind current = ToolKind::Brush;
  EraseTarget eraseTarget = EraseTarget::Color;
  BrushTool brush{BrushMode::Paint};
  BrushTool mask{BrushMode::Paint, LayerKind::Mask};
  BrushTool region{BrushMode::Paint, LayerKind::Regions};
  BrushTool eraseColor{BrushMode::Erase};
  BrushTool eraseMask{BrushMode::Erase, LayerKind::Mask};
  BrushTool eraseRegions{BrushMode::Erase, LayerKind::Regions};
  StrokeEraserTool eraseStrokes;
  StrokeTool stroke;
  CombTool comb;
  SelectTool select;
  EyedropperTool eyedropper;

  Tool& tool(ToolKind kind);
  const Tool& tool(ToolKind kind) const { return const_cast<ToolBox*>(this)->tool(kind); }
  Tool& currentTool() { return tool(current); }
  const Tool& currentTool() const { return tool(current); }
  /// Makes `kind` current; a painting tool makes its layer the eraser's target, a stroke tool
  /// the strokes.
  void choose(ToolKind kind);
};

/// Removes the selected strokes of the frame, or its last one when none is selected (one undo
/// step); false when the frame has none.
bool deleteStrokes(Document& document, int frame, std::vector<int>* selection);

}  // namespace plume::ui
