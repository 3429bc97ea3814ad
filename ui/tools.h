#pragma once
/// Tools turn pointer events on an exemplar's canvas into commands on the Document: the colour
/// brush and the eraser (BrushStroke, live, one LayerPatch per drag), the annotation-stroke tool
/// (a directed polyline whose path gives the stroke's length and orientation and whose width is
/// the brush size), and the eyedropper. They never see the window: the canvas panel, a replay
/// or a test feeds them PointerEvents in layer pixels.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "ui/brush.h"
#include "ui/document.h"

namespace plume::ui {

enum class ToolKind { Brush, Stroke, Eraser, Eyedropper };
const char* toolName(ToolKind kind);
/// The tool's shortcut key as a letter: B, S, E, I.
char toolShortcut(ToolKind kind);

/// A pointer event in layer pixels (pixel centres at integers, x right, y down).
struct PointerEvent {
  glm::vec2 pos{0.0f};
  bool shift = false;  ///< stroke tool: constrain to a straight line
  bool alt = false;    ///< brush: pick the colour instead of painting
};

/// What tools read and edit besides the document.
struct ToolContext {
  Document& document;
  int frame;              ///< the exemplar frame the canvas shows
  BrushSettings& brush;   ///< size, hardness, opacity, colours
  /// Where the eyedropper picks when the colour layer is transparent there (the intensity
  /// view, RGB sRGB in [0, 1]); may be null.
  const Image* pickFallback = nullptr;
  int* selectedStroke = nullptr;  ///< index into the frame's strokes, −1 none; may be null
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

/// Colour brush (BrushMode::Paint) or eraser (Erase) on the colour layer; Alt picks instead.
class BrushTool final : public Tool {
 public:
  explicit BrushTool(BrushMode mode, LayerKind layer = LayerKind::Color) : mode_(mode), layer_(layer) {}
  void press(ToolContext& ctx, const PointerEvent& e) override;
  void drag(ToolContext& ctx, const PointerEvent& e) override;
  void release(ToolContext& ctx, const PointerEvent& e) override;
  void cancel(ToolContext& ctx) override;
  bool active() const override { return stroke_ != nullptr || picking_; }

 private:
  BrushMode mode_;
  LayerKind layer_;
  std::unique_ptr<BrushStroke> stroke_;
  bool picking_ = false;
};

/// Draws a directed annotation stroke. A click without a drag selects the stroke under it.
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

/// One of each tool and which is current.
struct ToolBox {
  ToolKind current = ToolKind::Brush;
  BrushTool brush{BrushMode::Paint};
  BrushTool eraser{BrushMode::Erase};
  StrokeTool stroke;
  EyedropperTool eyedropper;
  Tool& tool(ToolKind kind);
  const Tool& tool(ToolKind kind) const { return const_cast<ToolBox*>(this)->tool(kind); }
  Tool& currentTool() { return tool(current); }
  const Tool& currentTool() const { return tool(current); }
};

/// Removes the selected stroke of the frame, or its last one when none is selected; false when
/// the frame has none.
bool deleteStroke(Document& document, int frame, int* selectedStroke);

}  // namespace plume::ui
