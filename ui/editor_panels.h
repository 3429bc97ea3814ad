#pragma once
/// The authoring panels around the canvas: the main menu, the exemplar gallery, the tools panel
/// (tools, brush, colours, feature view, layers, history), the status bar, the path dialogs and
/// the unsaved-changes prompt, plus the keyboard shortcuts. Like the other panels they own
/// nothing; what they cannot do themselves (open, save, undo, add an exemplar…) they append to
/// EditorState::actions for the app to carry out.
#include <filesystem>
#include <string>
#include <vector>

#include <imgui.h>

#include "ui/app_state.h"
#include "ui/document.h"
#include "ui/editor_state.h"
#include "ui/panels.h"
#include "ui/selection_plot.h"
#include "util/json_reader.h"

namespace plume::ui {

enum class ActionKind {
  Open,            ///< path: a project folder or a scene
  Save,
  SaveAs,          ///< path: the folder
  NewProject,      ///< path: the folder for the bare scene's project
  Close,
  Quit,
  Undo,
  Redo,
  DeleteStroke,    ///< the selected one, or the last
  AddExemplar,     ///< frame
  RemoveExemplar,  ///< frame
  CancelJobs,
  SelectFeatures,  ///< retrain choosing the features anew
  SetStyle,        ///< value: the project's new render settings (Project::style); path: the label
  ImportLayer,      ///< path: a picture; value: "colour", "mask" or "regions"; frame: the exemplar
  ExportLayer,      ///< the same, the picture to write
  RestoreRecovery,  ///< open the recovery copy of unsaved work found at opening
  DiscardRecovery,
  KeepSnapshot,    ///< keep the current style and render settings as A (A/B comparison)
  DropSnapshot,
  Export,          ///< EditorState::exportSettings
  CancelExport,
  AddLabel,           ///< value: {"name": …, "color": [r, g, b]} (null: the next free colour)
  RenameLabel,        ///< frame: the label's index; path: the new name
  RecolorLabel,       ///< frame: the label's index; value: [r, g, b]
  RemoveLabel,        ///< frame: the label's index
  AddSwatch,          ///< value: [r, g, b]
  RemoveSwatch,       ///< frame: the swatch's index
  SetSelectionWidth,  ///< value: the selected strokes' new width in exemplar pixels
  StartFromRender,    ///< frame: the exemplar; confirmed: replacing its painted layers was agreed to
};

struct Action {
  ActionKind kind;
  std::string path;
  int frame = 0;
  bool confirmed = false;  ///< Open / Quit / Close: the unsaved-changes prompt was answered
  json::Json value;        ///< SetStyle: the new settings
  bool operator==(const Action&) const = default;
};

/// What the menus and prompts need to know of the app.
struct MenuModel {
  bool projectOpen = false;
  bool bareScene = false;  ///< a scene without a project is open
  bool modified = false;
  bool busy = false;  ///< a job that can be cancelled runs
  std::string undoLabel, redoLabel;  ///< "" when there is nothing to undo / redo
  std::vector<std::string> recent;   ///< recent projects, newest first
  std::vector<std::string> recentPlaces;  ///< folders files were recently chosen in, newest first
  std::string projectName;           ///< for the prompt
  int frame = 0;                     ///< the current frame
  bool frameIsExemplar = false;
  bool canAddExemplar = false;  ///< the scene is open (exemplar size known)
  bool exporting = false;       ///< an export runs (quitting stops it)
  std::string projectDir;       ///< for the export's command line
  std::string recoveryOffer;    ///< a recovery copy of unsaved work was found: when it was written ("" none)
};

/// The app's windows on screen: menu bar on top, gallery left, tools right, canvas in the
/// middle, timeline and status bar at the bottom.
struct EditorLayout {
  PanelRect gallery, canvas, tools, style, timeline, status;
  float menuHeight = 0.0f;
};
EditorLayout computeEditorLayout(ImVec2 displaySize, float menuHeight);

void drawMainMenu(const MenuModel& model, EditorState& editor, std::vector<Action>& actions);

/// One exemplar in the gallery.
struct GalleryItem {
  int frame = 0;
  int width = 0, height = 0;
  ImTextureID view = nullptr;   ///< its feature view (null: not loaded yet)
  ImTextureID color = nullptr;  ///< its painted colour layer (null: none)
  bool validation = false;
  std::size_t strokes = 0;
  bool painted = false;  ///< has a colour layer
  std::string note;      ///< "computing features 40%" and the like
};

/// Thumbnails of the exemplar frames (click: select and jump there), the validation frame,
/// add / remove. Returns true when it changed AppState.
/// `selection`, when it has steps, is plotted under them (ui/selection_plot.h).
bool drawGalleryPanel(const std::vector<GalleryItem>& items, const MenuModel& model, std::optional<int> validation,
                      AppState& state, std::vector<Action>& actions, const PanelRect& rect,
                      const SelectionPlotModel* selection = nullptr);

/// What the tools panel shows besides EditorState.
struct ToolsModel {
  std::vector<std::string> views;  ///< feature views of the current exemplar
  const UndoStack* history = nullptr;
  bool hasColor = false, hasMask = false, hasRegions = false;
  std::size_t strokes = 0;
  int frame = 0;                    ///< the current frame
  bool exemplar = false;            ///< it is an exemplar (the layer tools apply)
  float selectionWidth = 0.0f;      ///< mean width of the selected strokes, exemplar pixels
  const std::vector<project::RegionLabel>* labels = nullptr;  ///< the project's region labels
  const std::vector<glm::vec3>* swatches = nullptr;          ///< the project's swatches
  /// Every feature channel's value under the cursor (name, value); empty when off the exemplar.
  std::vector<std::pair<std::string, std::string>> values;
};
void drawToolsPanel(const ToolsModel& model, EditorState& editor, std::vector<Action>& actions,
                    const PanelRect& rect);

void drawStatusBar(const std::string& left, const std::string& right, const PanelRect& rect);

/// The typed-path dialog of editor.dialog (Open, Save As, New project), with recent entries.
void drawPathDialog(const MenuModel& model, EditorState& editor, std::vector<Action>& actions);

/// The unsaved-changes prompt while editor.pending is set: Save (then go on), Discard (go on),
/// Cancel.
void drawUnsavedPrompt(const MenuModel& model, EditorState& editor, std::vector<Action>& actions);
/// The recovery prompt while model.recoveryOffer is set: Restore (the unsaved work, to be saved)
/// or Discard (the copy is deleted).
void drawRecoveryPrompt(const MenuModel& model, std::vector<Action>& actions);

/// While editor.confirmFromRender is set: asks before "start from the render" replaces the
/// painted layers and strokes of that exemplar (Replace dispatches it again, confirmed).
void drawFromRenderPrompt(EditorState& editor, std::vector<Action>& actions);

/// Keyboard shortcuts (ignored while a text field has the keyboard): B S E I tools, [ ] size,
/// X swap colours, F fit, 1 one-to-one, Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y undo / redo, Delete
/// stroke, Ctrl+S save, Ctrl+Shift+S save as, Ctrl+O open.
void handleShortcuts(const MenuModel& model, EditorState& editor, std::vector<Action>& actions);

/// Every shortcut as (keys, what it does), for the help and the docs.
std::vector<std::pair<std::string, std::string>> shortcutList();
/// The shortcut overlay (F1, Help > Shortcuts: shortcutList()) and the about box, when shown.
void drawHelp(EditorState& editor);

}  // namespace plume::ui
