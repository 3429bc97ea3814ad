#pragma once
/// What the artist is doing on the canvas, as plain data beside AppState: the tools and brush,
/// the feature view shown under the layers, each layer's visibility and opacity, zoom and pan,
/// the selected stroke, the pixel under the cursor, and the dialogs that are open. Panels read
/// and edit it; it owns no GL objects, threads or project data.
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "ui/export_job.h"
#include "ui/file_browser.h"
#include "ui/tools.h"

namespace plume::ui {

/// Zoom and pan of the canvas. Screen = imageOrigin + (p + 0.5)·zoom for a layer pixel centre p.
struct CanvasView {
  float zoom = 1.0f;         ///< screen pixels per layer pixel, [1/32, 64]
  glm::vec2 pan{0.0f};       ///< offset of the image centre from the canvas centre, screen pixels
  bool fitRequested = true;  ///< fit the image to the canvas on the next frame
  bool oneToOneRequested = false;
  // Written by the canvas panel each frame (for replays and tests):
  glm::vec2 imageOrigin{0.0f};  ///< screen position of the image's top-left corner
  glm::vec2 canvasMin{0.0f}, canvasMax{0.0f};
  bool panning = false;
};

/// How one layer is shown.
struct LayerDisplay {
  bool visible = true;
  float opacity = 1.0f;  ///< [0, 1]
};

enum class BasisDisplay { Lic, Arrows };

/// What the canvas shows of the painted preview (issue 13): nothing, the painted frame in place of
/// the exemplar's layers, or the two side by side.
/// How the canvas shows the painted preview: not at all, alone, beside the exemplar, or the
/// kept snapshot A beside the current style B.
enum class PreviewMode { Off, Painted, SideBySide, Compare };
const char* previewModeName(PreviewMode mode);

/// A modal dialog asking for a path.
enum class PathDialog { None, Open, SaveAs, NewProject, Export, ImportLayer, ExportLayer };

/// What to do once the unsaved-changes prompt is answered.
enum class PendingAction { None, Open, Quit };

struct EditorState {
  bool showShortcuts = false;  ///< the shortcut overlay (F1)
  bool showAbout = false;
  int layerChoice = 0;  ///< the layer the import / export dialogs act on: colour, mask, regions
  ToolBox tools;
  BrushSettings brush;
  std::string view = "intensity";  ///< the feature view under the layers
  BasisDisplay basisDisplay = BasisDisplay::Lic;
  PreviewMode preview = PreviewMode::SideBySide;
  LayerDisplay featureLayer{true, 1.0f};
  LayerDisplay colorLayer{true, 0.85f};
  LayerDisplay maskLayer{false, 1.0f};
  LayerDisplay regionLayer{true, 0.55f};
  LayerDisplay strokeLayer{true, 1.0f};
  CanvasView canvas;
  std::vector<int> selection;  ///< the selected strokes of the current exemplar, ascending
  int currentLabel = 0;        ///< the region brush's label: an index into Project::labels
  /// The label names as typed in the tools panel; row `editingLabel` is being edited (−1: none).
  std::vector<std::string> labelNames;
  int editingLabel = -1;
  float selectionWidthInput = 0.0f;  ///< the selection-width field while it is dragged
  std::optional<glm::ivec2> hoverPixel;  ///< layer pixel under the cursor

  PathDialog dialog = PathDialog::None;
  std::string pathInput;      ///< the path the dialog opens at (and the last one chosen)
  FileBrowser browser;        ///< the path dialogs' file browser
  std::string dialogMessage;  ///< why the typed path was refused
  int newProjectWidth = 512;
  int newProjectQuality = 1;  ///< draft, standard, reference
  PendingAction pending = PendingAction::None;
  std::string pendingPath;
  bool confirmOverwrite = false;  ///< Save As onto an existing project asks first
  bool quit = false;              ///< the app may close now
  std::string styleError;         ///< why the last render-settings edit was refused
  ExportSettings exportSettings;  ///< the Export dialog's choices
  bool exportSettingsFor = false; ///< exportSettings were filled in for the open project
  /// "Start from the render" on a painted exemplar asks first: the frame it asks about (−1 none).
  int confirmFromRender = -1;
};

}  // namespace plume::ui
