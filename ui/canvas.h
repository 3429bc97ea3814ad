#pragma once
/// The canvas: an exemplar frame's feature view under its painted layers and its annotation
/// strokes (drawn as the oriented ribbons they stand for), with zoom (wheel), pan (middle drag
/// or Space + drag), fit and 1:1, a brush cursor and the colour map's legend. Mouse input on it
/// goes to the current tool as PointerEvents in layer pixels. A panel function: it owns nothing
/// and needs no GL (textures come in as ImTextureIDs), so tests build it window-less.
#include <string>
#include <vector>

#include <imgui.h>

#include "features/frame_features.h"
#include "ui/editor_state.h"
#include "ui/feature_views.h"
#include "ui/panels.h"

namespace plume::ui {

struct CanvasContent {
  int frame = 0;
  const learn::ExemplarAnnotation* exemplar = nullptr;  ///< null: nothing to paint on
  const FeatureView* view = nullptr;                    ///< the feature view (null: not loaded yet)
  ImTextureID viewTexture = nullptr;
  const features::FrameFeatures* features = nullptr;  ///< for basis arrows; may be null
  ImTextureID colorTexture = nullptr;
  ImTextureID maskTexture = nullptr;
  ImTextureID regionsTexture = nullptr;
  const Image* pickFallback = nullptr;  ///< the intensity view, for the eyedropper
  std::string message;                  ///< shown when there is nothing to paint on
  ImTextureID previewTexture = nullptr;  ///< the painted preview of the frame (null: none yet)
  int previewWidth = 0, previewHeight = 0;
  bool previewStale = false;  ///< painted with an older style than the current one
  std::string previewNote;    ///< under the preview: strokes, timings, or why there is none
  ImTextureID snapshotTexture = nullptr;  ///< A/B: the frame painted with the kept snapshot A (null: none yet)
  std::string snapshotNote;
  /// The frame's size when there is no exemplar (a preview of another frame); 0: none.
  int frameWidth = 0, frameHeight = 0;
};

/// Screen position of layer pixel centre p, and back.
glm::vec2 imageToScreen(const CanvasView& view, glm::vec2 p);
glm::vec2 screenToImage(const CanvasView& view, glm::vec2 s);

/// Places an image of w × h on the canvas [canvasMin, canvasMax]: fits it when fitRequested,
/// shows it 1:1 when oneToOneRequested, and updates imageOrigin.
void layoutCanvas(CanvasView& view, glm::vec2 canvasMin, glm::vec2 canvasMax, int w, int h);
/// Zooms by `factor` (the result clamped to [1/32, 64]) about the screen point `about`,
/// keeping the image point under it fixed, for an image of w × h.
void zoomCanvas(CanvasView& view, float factor, glm::vec2 about, int w, int h);

/// Draws the canvas window and routes its mouse input to the current tool of `editor` (when
/// `document` and content.exemplar are set). Returns true when the document changed.
bool drawCanvasPanel(const CanvasContent& content, EditorState& editor, Document* document, const PanelRect& rect);

}  // namespace plume::ui
