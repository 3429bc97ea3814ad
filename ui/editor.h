#pragma once
/// The authoring app's frame: everything between ImGui::NewFrame and ImGui::Render. It owns
/// the Session (project, scene, jobs), the GL textures mirroring the project, the plain state
/// the panels edit, and carries out the Actions the panels ask for. It runs on the UI thread
/// with the window's GL context current; the main loop (ui/app.cpp) owns the window, the event
/// wait and the swap.
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ui/app_config.h"
#include "ui/app_state.h"
#include "ui/canvas.h"
#include "ui/canvas_textures.h"
#include "ui/density_preview.h"
#include "ui/editor_panels.h"
#include "ui/editor_state.h"
#include "ui/layer_watch.h"
#include "ui/model_views.h"
#include "ui/replay.h"
#include "ui/session.h"
#include "ui/sequence_painter.h"
#include "ui/style_loop.h"

namespace plume::ui {

class GpuWorker;

class Editor final : public ReplayHost {
 public:
  /// `wake` posts an empty event to the window (called from job threads).
  Editor(GpuWorker* worker, std::function<void()> wake, AppConfig config);
  ~Editor() override;

  /// Opens a project folder or a scene at start.
  void open(const std::string& path) { dispatch({.kind = ActionKind::Open, .path = path, .confirmed = true}); }

  /// Takes finished jobs and the document's changes (before the frame is built).
  void update(double dt);
  /// Builds every window for this frame.
  void draw();
  /// Carries out the actions the frame's panels asked for.
  void act();

  /// The window may close now (quit confirmed, or nothing unsaved).
  bool wantsQuit() const { return editor_.quit; }
  /// The window's close button: asks first when there are unsaved changes.
  void requestQuit() { dispatch({ActionKind::Quit}); }
  /// Something runs that needs frames drawn (jobs, playback, a drag).
  bool animating() const;
  bool screenshotRequested() const { return screenshot_.has_value(); }
  /// A screenshot asked for this frame (cleared when taken).
  std::optional<std::filesystem::path> takeScreenshotRequest();
  std::string windowTitle() const;
  const AppConfig& config() const { return config_; }
  AppConfig& config() { return config_; }

  // ReplayHost
  void dispatch(const Action& action) override;
  bool idle() const override;
  EditorState& editor() override { return editor_; }
  AppState& state() override { return state_; }
  void screenshot(const std::filesystem::path& path) override { screenshot_ = path; }
  bool viewShown(const std::string& name) const override { return shownView_ == name; }
  json::Json timings() const override;
  bool sequenceDone(int frames) const override;
  json::Json projectStyle() const override {
    return session_.document() ? session_.document()->project().style : json::Json();
  }

 private:
  void showMessages(const std::vector<SessionMessage>& messages);
  void documentOpened();
  void requestFeatures();
  void offerProject();
  void previewContent(CanvasContent& content);
  void snapshotContent(CanvasContent& content);
  void layerFile(const Action& action);  ///< ImportLayer / ExportLayer
  // ui/editor_tools.cpp
  ToolsModel toolsModel() const;
  /// Keeps the tools' state valid as the project changes (selection, current label).
  void syncTools();
  /// Labels, swatches, the selection's width, start from the render.
  void toolAction(const Action& action);
  void startFromRender(int frame, bool confirmed);
  /// Reloads the layers whose linked picture changed on disk (one undoable step each).
  void reloadChangedLayers();
  void updateFrameStates();
  void updateModelViews();
  const project::RenderSettings* projectRenderSettings();
  MenuModel menuModel() const;
  std::vector<GalleryItem> galleryItems();
  CanvasContent canvasContent();
  const Image* intensityImage(int frame);
  std::string hoverText() const;
  std::vector<std::pair<std::string, std::string>> hoverValues() const;
  void drawHoverValues();
  void addExemplar(int frame);
  /// Carries out one action.
  void perform(const Action& action);
  /// An action that would lose unsaved changes asks first (sets editor_.pending); true if so.
  bool askFirst(const Action& action, PendingAction pending);
  void openPath(const std::string& path);
  void startSave(std::optional<std::filesystem::path> dir);
  void makeProject(const std::string& dir);
  void closeProject();
  void requestExport();
  void fillExportDefaults();
  void updateExport();
  const scene::Scene& timelineScene();

  std::function<void()> wake_;
  AppConfig config_;
  Session session_;
  StyleLoop loop_;
  SequencePainter sequence_;
  CanvasTextures textures_;
  DensityPreview preview_;
  AppState state_;
  EditorState editor_;
  std::vector<Action> actions_;
  std::optional<Action> afterSave_;
  std::optional<std::filesystem::path> screenshot_;
  std::string shownView_;
  std::map<int, Image> intensityImages_;
  std::map<int, double> firstViewSeconds_;
  std::shared_ptr<scene::Scene> rangeScene_;  ///< the exemplars' frame range until the scene opens
  bool wasSaving_ = false;
  std::string offeredFor_;
  PreviewMode shownMode_ = PreviewMode::SideBySide;  ///< to fit the canvas when the mode changes
  /// The project's render settings as plume-cli render takes them, and the style text they are of.
  std::optional<project::RenderSettings> renderSettings_;
  std::unique_ptr<ExportJob> export_;
  std::optional<ModelViews> modelViews_;  ///< of the current exemplar's latest preview
  std::unique_ptr<Job<ModelViews>> modelJob_;
  std::optional<ExportSettings> exportPending_;  ///< waits for the save and the full retrain
  std::chrono::steady_clock::time_point exportRequestedAt_;  ///< the export's request (its time: to the end)
  double lastExportSeconds_ = 0.0;
  std::string renderSettingsOf_ = "\x01";
  int selectionFrame_ = 0;  ///< the frame editor_.selection belongs to
  ToolKind lastTool_ = ToolKind::Brush;  ///< the tool current at the last syncTools()
  LayerWatcher watcher_;    ///< layers exported or imported this session, reloaded when their file changes
  std::chrono::steady_clock::time_point lastWatch_;  ///< the bare scene the new-project dialog was offered for
};

}  // namespace plume::ui
