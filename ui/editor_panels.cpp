#include "ui/editor_panels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "scene/builtin/builtin_scenes.h"

namespace plume::ui {
namespace {

/// Letter keys are their upper-case ASCII codes in GLFW (the key index ImGui's backend uses).
bool pressed(char key, bool repeat = false) { return ImGui::IsKeyPressed(int(key), repeat); }

/// F1's key index: ImGui 1.86's GLFW backend indexes io.KeysDown by GLFW key codes (GLFW_KEY_F1).
constexpr int kKeyF1 = 290;


}  // namespace

EditorLayout computeEditorLayout(ImVec2 displaySize, float menuHeight) {
  const float w = std::max(displaySize.x, 640.0f), h = std::max(displaySize.y, 400.0f);
  const float s = uiScale();  // the side panels and bars grow with the font (HiDPI)
  const float gallery = std::clamp(w * 0.18f, 220.0f * s, 320.0f * s);
  const float tools = std::clamp(w * 0.18f, 250.0f * s, 320.0f * s);
  const float status = 24.0f * s, timeline = 92.0f * s;
  const float top = menuHeight, bottom = h - status - timeline;
  EditorLayout l;
  l.menuHeight = menuHeight;
  l.gallery = {{0, top}, {gallery, bottom - top}};
  l.canvas = {{gallery, top}, {w - gallery - tools, bottom - top}};
  const float toolsHeight = std::floor(0.58f * (bottom - top));
  l.tools = {{w - tools, top}, {tools, toolsHeight}};
  l.style = {{w - tools, top + toolsHeight}, {tools, bottom - top - toolsHeight}};
  l.timeline = {{0, bottom}, {w, timeline}};
  l.status = {{0, h - status}, {w, status}};
  return l;
}

void drawMainMenu(const MenuModel& m, EditorState& ed, std::vector<Action>& actions) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open...", "Ctrl+O")) ed.dialog = PathDialog::Open;
    if (ImGui::BeginMenu("Open recent", !m.recent.empty())) {
      for (const std::string& r : m.recent)
        if (ImGui::MenuItem(r.c_str())) actions.push_back({ActionKind::Open, r});
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Make a project for this scene...", nullptr, false, m.bareScene))
      ed.dialog = PathDialog::NewProject;
    ImGui::Separator();
    if (ImGui::MenuItem("Save", "Ctrl+S", false, m.projectOpen)) actions.push_back({ActionKind::Save});
    if (ImGui::MenuItem("Save as...", "Ctrl+Shift+S", false, m.projectOpen)) ed.dialog = PathDialog::SaveAs;
    if (ImGui::MenuItem("Export...", "Ctrl+E", false, m.projectOpen && !m.exporting)) ed.dialog = PathDialog::Export;
    if (ImGui::MenuItem("Cancel the export", nullptr, false, m.exporting)) actions.push_back({ActionKind::CancelExport});
    if (ImGui::MenuItem("Close", nullptr, false, m.projectOpen || m.bareScene)) actions.push_back({ActionKind::Close});
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) actions.push_back({ActionKind::Quit});
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    const std::string undo = m.undoLabel.empty() ? "Undo" : "Undo " + m.undoLabel;
    const std::string redo = m.redoLabel.empty() ? "Redo" : "Redo " + m.redoLabel;
    if (ImGui::MenuItem(undo.c_str(), "Ctrl+Z", false, !m.undoLabel.empty())) actions.push_back({ActionKind::Undo});
    if (ImGui::MenuItem(redo.c_str(), "Ctrl+Shift+Z", false, !m.redoLabel.empty()))
      actions.push_back({ActionKind::Redo});
    ImGui::Separator();
    if (ImGui::MenuItem("Delete strokes", "Del", false, m.projectOpen)) actions.push_back({ActionKind::DeleteStroke});
    const std::string add = fmt::format("Add frame {} as exemplar", m.frame);
    if (ImGui::MenuItem(add.c_str(), nullptr, false, m.canAddExemplar && !m.frameIsExemplar))
      actions.push_back({.kind = ActionKind::AddExemplar, .frame = m.frame});
    const std::string remove = fmt::format("Remove exemplar {}", m.frame);
    if (ImGui::MenuItem(remove.c_str(), nullptr, false, m.frameIsExemplar))
      actions.push_back({.kind = ActionKind::RemoveExemplar, .frame = m.frame});
    ImGui::Separator();
    if (ImGui::MenuItem("Import a layer from a picture...", nullptr, false, m.frameIsExemplar))
      ed.dialog = PathDialog::ImportLayer;
    if (ImGui::MenuItem("Export a layer as PNG...", nullptr, false, m.frameIsExemplar)) {
      ed.dialog = PathDialog::ExportLayer;
      ed.pathInput = (std::filesystem::path(m.projectDir) / fmt::format("layer_{:04d}.png", m.frame)).string();
    }
    if (ImGui::MenuItem("Start from the render", nullptr, false, m.frameIsExemplar))
      actions.push_back({.kind = ActionKind::StartFromRender, .frame = m.frame});
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    if (ImGui::MenuItem("Fit", "F")) ed.canvas.fitRequested = true;
    if (ImGui::MenuItem("1:1", "1")) ed.canvas.oneToOneRequested = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::MenuItem("Shortcuts", "F1", &ed.showShortcuts);
    if (ImGui::MenuItem("About Plume")) ed.showAbout = true;
    ImGui::EndMenu();
  }
  if (m.busy && ImGui::MenuItem("Cancel")) actions.push_back({ActionKind::CancelJobs});
  ImGui::EndMainMenuBar();
}

bool drawGalleryPanel(const std::vector<GalleryItem>& items, const MenuModel& m, std::optional<int> validation,
                      AppState& state, std::vector<Action>& actions, const PanelRect& rect,
                      const SelectionPlotModel* selection) {
  placeWindow(rect);
  const int before = state.frame;
  if (!ImGui::Begin("Exemplars", nullptr, kTiledWindow)) {
    ImGui::End();
    return false;
  }
  if (!m.projectOpen) {
    ImGui::TextWrapped(m.bareScene ? "This scene has no project yet. File > Make a project for this scene... "
                                     "selects its exemplar frames automatically."
                                   : "Open a project (File > Open, Ctrl+O).");
    ImGui::End();
    return false;
  }
  ImGui::Text("%zu exemplar frame%s", items.size(), items.size() == 1 ? "" : "s");
  if (validation) {
    ImGui::SameLine();
    ImGui::TextDisabled("| validation: %d", *validation);
    tooltip("the frame exemplar selection kept aside to measure the style's error");
  }
  const float width = ImGui::GetContentRegionAvail().x;
  for (const GalleryItem& it : items) {
    ImGui::PushID(it.frame);
    const bool selected = it.frame == state.frame;
    const float h = it.width > 0 ? width * float(it.height) / float(it.width) : width;
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    if (ImGui::InvisibleButton("##thumb", ImVec2(width, std::min(h, width * 1.5f)))) {
      state.frame = it.frame;
      state.playing = false;
    }
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const ImVec2 p1 = ImGui::GetItemRectMax();
    draw->AddRectFilled(p0, p1, IM_COL32(20, 20, 24, 255));
    if (it.view) draw->AddImage(it.view, p0, p1);
    if (it.color) draw->AddImage(it.color, p0, p1, {0, 0}, {1, 1}, IM_COL32(255, 255, 255, 210));
    if (!it.view && !it.color) draw->AddText({p0.x + 8, p0.y + 8}, IM_COL32(180, 180, 180, 255), "loading...");
    draw->AddRect(p0, p1, selected ? IM_COL32(255, 190, 60, 255) : IM_COL32(80, 80, 90, 255), 0.0f, 0,
                  selected ? 3.0f : 1.0f);
    const std::string label = fmt::format("frame {}", it.frame);
    const ImVec2 ts = ImGui::CalcTextSize(label.c_str());
    draw->AddRectFilled(p0, {p0.x + ts.x + 10, p0.y + ts.y + 7}, IM_COL32(0, 0, 0, 170));
    draw->AddText({p0.x + 5, p0.y + 3}, IM_COL32(240, 240, 240, 255), label.c_str());
    if (ImGui::BeginPopupContextItem("##exemplar")) {
      if (ImGui::MenuItem("Remove this exemplar")) actions.push_back({.kind = ActionKind::RemoveExemplar, .frame = it.frame});
      ImGui::EndPopup();
    }
    ImGui::TextDisabled("%s, %zu stroke%s%s%s", it.painted ? "painted" : "not painted", it.strokes,
                        it.strokes == 1 ? "" : "s", it.note.empty() ? "" : " | ", it.note.c_str());
    ImGui::Spacing();
    ImGui::PopID();
  }
  ImGui::Separator();
  ImGui::BeginDisabled(!m.canAddExemplar || m.frameIsExemplar);
  if (ImGui::Button(fmt::format("Add frame {}", m.frame).c_str(), ImVec2(-1, 0)))
    actions.push_back({.kind = ActionKind::AddExemplar, .frame = m.frame});
  ImGui::EndDisabled();
  tooltip("make the current frame an exemplar to paint (any frame of the shot)");
  ImGui::BeginDisabled(!m.frameIsExemplar);
  if (ImGui::Button(fmt::format("Remove frame {}", m.frame).c_str(), ImVec2(-1, 0)))
    actions.push_back({.kind = ActionKind::RemoveExemplar, .frame = m.frame});
  ImGui::EndDisabled();
  tooltip("remove the current exemplar and what is painted on it (undoable)");
  if (selection && !selection->steps.empty() && ImGui::CollapsingHeader("Exemplar selection", ImGuiTreeNodeFlags_DefaultOpen)) {
    drawSelectionPlot(*selection, state);
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    ImGui::TextWrapped("E per step (lower fits the shot better): orange the frames chosen, cyan the validation "
                       "frame, grey each step's runner-up%s%s",
                       selection->stopReason.empty() ? "" : ". Stopped: ", selection->stopReason.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
  return state.frame != before;
}

void drawStatusBar(const std::string& left, const std::string& right, const PanelRect& rect) {
  placeWindow(rect);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 4));
  ImGui::Begin("##status", nullptr, kTiledWindow | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  ImGui::PopStyleVar();
  const float rw = ImGui::CalcTextSize(right.c_str()).x;
  ImGui::PushClipRect(ImGui::GetCursorScreenPos(),
                      ImVec2(rect.pos.x + rect.size.x - rw - 20, rect.pos.y + rect.size.y), true);
  ImGui::TextUnformatted(left.c_str());
  ImGui::PopClipRect();
  ImGui::SameLine(std::max(10.0f, rect.size.x - rw - 10));
  ImGui::TextUnformatted(right.c_str());
  ImGui::End();
}

namespace {

/// The Export dialog: frames, canvas, formats, the output folder, and the command line it runs.
void drawExportDialog(const MenuModel& m, EditorState& ed, std::vector<Action>& actions) {
  constexpr const char* kId = "Export the shot###export_dialog";
  if (!ImGui::IsPopupOpen(kId)) ImGui::OpenPopup(kId);
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(660, 0), ImGuiCond_Appearing);
  if (!ImGui::BeginPopupModal(kId, nullptr)) return;
  ExportSettings& x = ed.exportSettings;
  ImGui::TextWrapped("Saves the project and its trained style, then paints the frames with `plume-cli render` in "
                     "the background.");
  ImGui::SetNextItemWidth(200);
  ImGui::InputInt2("frames (first, last)", &x.first);
  tooltip("the frames to paint, both included");
  x.last = std::max(x.first, x.last);
  ImGui::SetNextItemWidth(200);
  ImGui::InputInt("canvas width", &x.canvasWidth, 64, 256);
  tooltip("the painted frames' width in pixels (16 to 16384); the height follows the camera");
  x.canvasWidth = std::clamp(x.canvasWidth, 16, 16384);
  ImGui::Checkbox("EXR frames", &x.exr);
  tooltip("also write each painted frame as a linear EXR");
  ImGui::SameLine();
  ImGui::Checkbox("GIF", &x.gif);
  tooltip("also encode the frames as an animated GIF");
  ImGui::SameLine();
  ImGui::Checkbox("MP4 (needs ffmpeg)", &x.mp4);
  tooltip("also encode an MP4 video (ffmpeg must be installed)");
  ImGui::TextDisabled("PNG frames, the stroke files and the attribute EXRs are always written");
  std::string out = x.out.string();
  ImGui::SetNextItemWidth(-1);
  inputString("##out", out);
  tooltip("the output folder (made when missing; files Plume did not write are never replaced)");
  x.out = out;
  ImGui::TextDisabled("%s", exportCommandLine(m.projectDir, x).c_str());
  if (!ed.dialogMessage.empty()) ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.4f, 1.0f), "%s", ed.dialogMessage.c_str());
  const bool go = ImGui::Button("Export", ImVec2(120 * uiScale(), 0));
  tooltip("save, train and paint the frames in the background; the status bar shows the progress");
  if (go && !x.out.empty()) {
    actions.push_back({ActionKind::Export});
    ed.dialog = PathDialog::None;
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  const bool cancel = ImGui::Button("Cancel", ImVec2(120 * uiScale(), 0));
  tooltip("close without exporting (Esc)");
  if (cancel || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) {
    ed.dialog = PathDialog::None;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace

namespace {

/// What the browser calls a folder or file: a Plume project, a scene, a cache, a picture.
std::string classifyPath(const std::filesystem::path& p, bool dir) {
  std::error_code ec;
  if (dir) {
    if (std::filesystem::exists(p / "project.json", ec)) return "project";
    if (std::filesystem::exists(p / "scene.json", ec)) return "scene";
    return "";
  }
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".vdb") return "VDB cache";
  if (ext == ".blend") return "Blender file";
  if (ext == ".png" || ext == ".exr" || ext == ".tif" || ext == ".tiff" || ext == ".jpg" || ext == ".jpeg") return "picture";
  return "";
}

/// Sets the browser up for the dialog that just opened, at the dialog's path.
void openBrowser(EditorState& ed) {
  FileBrowser& fb = ed.browser;
  const FileFilter pictures{"Pictures (png, exr, tif, jpg)", {".png", ".exr", ".tif", ".tiff", ".jpg", ".jpeg"}};
  const FileFilter all{"All files", {}};
  fb.classify = classifyPath;
  fb.filter = 0;
  switch (ed.dialog) {
    case PathDialog::Open:
      fb.mode = BrowseMode::OpenAny;
      fb.chooseLabel = "Open";
      fb.filters = {{"Projects and scenes (json, vdb)", {".json", ".vdb"}}, all};
      break;
    case PathDialog::ImportLayer:
      fb.mode = BrowseMode::OpenFile;
      fb.chooseLabel = "Import";
      fb.filters = {pictures, all};
      break;
    case PathDialog::ExportLayer:
      fb.mode = BrowseMode::Save;
      fb.chooseLabel = "Export";
      fb.filters = {{"PNG", {".png"}}, all};
      break;
    default:  // Save as, New project: a folder
      fb.mode = BrowseMode::Save;
      fb.chooseLabel = ed.dialog == PathDialog::SaveAs ? "Save" : "Make";
      fb.filters = {{"Folders", {"/"}}, all};
      break;
  }
  browserOpenAt(fb, ed.pathInput);
}

const char* dialogHelp(PathDialog d) {
  switch (d) {
    case PathDialog::Open: return "A project folder (choose the folder), a scene file or folder, or a builtin scene below";
    case PathDialog::SaveAs: return "A new or empty folder, or an existing project to replace";
    case PathDialog::ImportLayer:
      return "A picture of the exemplar's size (painted in Krita or Photoshop): it replaces the layer (undoable) and "
             "is reloaded whenever the file changes";
    case PathDialog::ExportLayer:
      return "A new PNG file for the layer (an existing file is never overwritten); paint on it elsewhere and Plume "
             "reloads it";
    default: return "A new folder for the project; its exemplar frames are selected automatically";
  }
}

/// The action the chosen path asks for.
void choosePath(const MenuModel& m, EditorState& ed, std::vector<Action>& actions, const std::string& path) {
  const char* layers[] = {"colour", "mask", "regions"};
  ed.pathInput = path;
  if (ed.dialog == PathDialog::ImportLayer || ed.dialog == PathDialog::ExportLayer) {
    actions.push_back({.kind = ed.dialog == PathDialog::ImportLayer ? ActionKind::ImportLayer : ActionKind::ExportLayer,
                       .path = path,
                       .frame = m.frame,
                       .value = layers[std::clamp(ed.layerChoice, 0, 2)]});
    return;
  }
  const ActionKind k = ed.dialog == PathDialog::Open     ? ActionKind::Open
                       : ed.dialog == PathDialog::SaveAs ? ActionKind::SaveAs
                                                         : ActionKind::NewProject;
  actions.push_back({k, path});
}

}  // namespace

void drawPathDialog(const MenuModel& m, EditorState& ed, std::vector<Action>& actions) {
  if (ed.dialog == PathDialog::None) return;
  if (ed.dialog == PathDialog::Export) return drawExportDialog(m, ed, actions);
  const char* title = ed.dialog == PathDialog::Open          ? "Open###path_dialog"
                      : ed.dialog == PathDialog::SaveAs      ? "Save project as###path_dialog"
                      : ed.dialog == PathDialog::ImportLayer ? "Import a layer###path_dialog"
                      : ed.dialog == PathDialog::ExportLayer ? "Export a layer###path_dialog"
                                                             : "Make a project###path_dialog";
  if (!ImGui::IsPopupOpen("###path_dialog")) {
    ImGui::OpenPopup(title);
    ed.dialogMessage.clear();
    openBrowser(ed);
  }
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.45f), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(980.0f, display.x - 40), std::min(620.0f, display.y - 60)), ImGuiCond_Appearing);
  if (!ImGui::BeginPopupModal(title, nullptr)) return;
  ImGui::TextWrapped("%s", dialogHelp(ed.dialog));
  if (ed.dialog == PathDialog::NewProject) {
    ImGui::SetNextItemWidth(240);
    ImGui::SliderInt("exemplar width", &ed.newProjectWidth, 64, 2048, "%d px", ImGuiSliderFlags_AlwaysClamp);
    tooltip("the exemplars' width in pixels (their height follows the camera)");
    ImGui::SameLine();
    const char* qualities[] = {"draft", "standard", "reference"};
    ImGui::SetNextItemWidth(160);
    ImGui::Combo("feature quality", &ed.newProjectQuality, qualities, 3);
    tooltip("the feature preset: draft is fastest, reference the most accurate");
  }
  if (ed.dialog == PathDialog::ImportLayer || ed.dialog == PathDialog::ExportLayer) {
    const char* layers[] = {"colour", "mask", "regions"};
    ImGui::SetNextItemWidth(200);
    ImGui::Combo(fmt::format("layer of frame {}", m.frame).c_str(), &ed.layerChoice, layers, 3);
    tooltip("the exemplar's layer to import into or export");
  }
  if (ed.dialog == PathDialog::Open) {
    ImGui::TextDisabled("builtin scenes:");
    for (const scene::builtin::BuiltinInfo& b : scene::builtin::builtinScenes()) {
      ImGui::SameLine();
      if (ImGui::SmallButton(b.name.c_str())) choosePath(m, ed, actions, "builtin:" + b.name);
      tooltip(b.description.c_str());
    }
  }
  if (!ed.dialogMessage.empty()) ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.4f, 1.0f), "%s", ed.dialogMessage.c_str());
  const FileBrowserModel places{.recentPlaces = m.recentPlaces, .recentProjects = m.recent};
  if (const auto chosen = drawFileBrowser(ed.browser, places)) choosePath(m, ed, actions, chosen->string());
  if (ed.browser.cancelled) {
    ed.dialog = PathDialog::None;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void drawRecoveryPrompt(const MenuModel& m, std::vector<Action>& actions) {
  if (m.recoveryOffer.empty()) return;
  constexpr const char* kId = "Recover unsaved work###recovery";
  if (!ImGui::IsPopupOpen(kId)) ImGui::OpenPopup(kId);
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal(kId, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("%s was not saved when Plume last stopped.", m.projectName.c_str());
  ImGui::Text("Its unsaved work was autosaved at %s.", m.recoveryOffer.c_str());
  ImGui::TextDisabled("Restore opens that work (save it to keep it); Discard deletes the copy.");
  if (ImGui::Button("Restore", ImVec2(110 * uiScale(), 0))) {
    actions.push_back({ActionKind::RestoreRecovery});
    ImGui::CloseCurrentPopup();
  }
  tooltip("open the autosaved work (unsaved: save it to keep it)");
  ImGui::SameLine();
  if (ImGui::Button("Discard", ImVec2(110 * uiScale(), 0))) {
    actions.push_back({ActionKind::DiscardRecovery});
    ImGui::CloseCurrentPopup();
  }
  tooltip("delete the recovery copy and open the project as last saved");
  ImGui::EndPopup();
}

void drawUnsavedPrompt(const MenuModel& m, EditorState& ed, std::vector<Action>& actions) {
  if (ed.pending == PendingAction::None) return;
  constexpr const char* kId = "Unsaved changes###unsaved";
  if (!ImGui::IsPopupOpen(kId)) ImGui::OpenPopup(kId);
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal(kId, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  if (m.exporting && ed.pending == PendingAction::Quit)
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "An export is running: quitting stops it.");
  if (m.modified)
  ImGui::Text("Save the changes to %s before %s?", m.projectName.c_str(),
              ed.pending == PendingAction::Quit ? "quitting"
              : ed.pendingPath.empty()          ? "closing it"
                                                : "opening another");
  const Action next = ed.pending == PendingAction::Quit ? Action{.kind = ActionKind::Quit, .confirmed = true}
                      : ed.pendingPath.empty()
                          ? Action{.kind = ActionKind::Close, .confirmed = true}
                          : Action{.kind = ActionKind::Open, .path = ed.pendingPath, .confirmed = true};
  auto close = [&] {
    ed.pending = PendingAction::None;
    ImGui::CloseCurrentPopup();
  };
  if (m.modified && ImGui::Button("Save", ImVec2(110 * uiScale(), 0))) {
    actions.push_back({ActionKind::Save});
    actions.push_back(next);
    close();
  }
  if (m.modified) tooltip("save the project, then go on");
  if (m.modified) ImGui::SameLine();
  if (ImGui::Button(m.modified ? "Discard" : "Quit", ImVec2(110 * uiScale(), 0))) {
    actions.push_back(next);
    close();
  }
  tooltip(m.modified ? "go on without saving: the changes are lost" : "quit");
  ImGui::SameLine();
  if (ImGui::Button("Cancel", ImVec2(110 * uiScale(), 0))) close();
  tooltip("stay, with the changes");
  ImGui::EndPopup();
}

void handleShortcuts(const MenuModel& m, EditorState& ed, std::vector<Action>& actions) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || ed.dialog != PathDialog::None || ed.pending != PendingAction::None) return;
  if (ImGui::IsKeyPressed(kKeyF1, false)) ed.showShortcuts = !ed.showShortcuts;
  const bool ctrl = io.KeyCtrl, shift = io.KeyShift;
  if (ctrl) {
    if (pressed('Z', true)) actions.push_back({shift ? ActionKind::Redo : ActionKind::Undo});
    if (pressed('Y', true)) actions.push_back({ActionKind::Redo});
    if (pressed('S')) {
      if (shift)
        ed.dialog = PathDialog::SaveAs;
      else if (m.projectOpen)
        actions.push_back({ActionKind::Save});
    }
    if (pressed('O')) ed.dialog = PathDialog::Open;
    if (pressed('E') && m.projectOpen && !m.exporting) ed.dialog = PathDialog::Export;
    if (pressed('Q')) actions.push_back({ActionKind::Quit});
    return;
  }
  if (ed.tools.currentTool().active()) return;  // no tool switch in the middle of a drag
  if (io.KeyAlt) {  // Alt+[ ]: the selected strokes' width
    if (pressed('[', true)) actions.push_back({.kind = ActionKind::SetSelectionWidth, .value = {{"scale", 1.0 / 1.15}}});
    if (pressed(']', true)) actions.push_back({.kind = ActionKind::SetSelectionWidth, .value = {{"scale", 1.15}}});
    return;
  }
  for (ToolKind k : kAllTools)
    if (pressed(toolShortcut(k))) ed.tools.choose(k);
  if (pressed('[', true)) ed.brush.size = std::max(1.0f, ed.brush.size / 1.15f);
  if (pressed(']', true)) ed.brush.size = std::min(1024.0f, ed.brush.size * 1.15f);
  if (pressed('X')) std::swap(ed.brush.color, ed.brush.secondary);
  if (pressed('F')) ed.canvas.fitRequested = true;
  if (pressed('P')) ed.preview = PreviewMode((int(ed.preview) + 1) % 3);
  if (pressed('1')) ed.canvas.oneToOneRequested = true;
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Delete), false) ||
      ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Backspace), false))
    actions.push_back({ActionKind::DeleteStroke});
}

void drawHelp(EditorState& ed) {
  if (ed.showShortcuts) {
    ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.45f),
                            ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    if (ImGui::Begin("Shortcuts (F1)", &ed.showShortcuts, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse)) {
      if (ImGui::BeginTable("##shortcuts", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
        for (const auto& [keys, what] : shortcutList()) {
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(keys.c_str());
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(what.c_str());
        }
        ImGui::EndTable();
      }
      ImGui::TextDisabled("F1 or Esc closes this; Help > Shortcuts opens it");
      if (ImGui::IsWindowFocused() && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false))
        ed.showShortcuts = false;
    }
    ImGui::End();
  }
  if (ed.showAbout) {
    ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.4f),
                            ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    if (ImGui::Begin("About Plume", &ed.showAbout, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse)) {
      ImGui::Text("Plume %s", PLUME_VERSION);
      ImGui::TextUnformatted("Painterly stroke animation of smoke, fire, clouds and fog:");
      ImGui::TextUnformatted("\"Stroke Transfer for Participating Media\" (SIGGRAPH 2025), as an app.");
      ImGui::TextDisabled("Dear ImGui %s", IMGUI_VERSION);
    }
    ImGui::End();
  }
}

std::vector<std::pair<std::string, std::string>> shortcutList() {
  return {{"B", "colour brush"},
          {"M", "mask brush (where the exemplar counts as medium)"},
          {"R", "region brush (the current region label)"},
          {"E", "eraser (the layer of the painting tool used last, or strokes)"},
          {"S", "stroke tool (drag: a directed stroke; click: select the stroke under the cursor)"},
          {"C", "comb (drag across strokes to turn them along the drag)"},
          {"V", "select / move strokes (click, Shift+click, drag a box; drag a selected stroke to move)"},
          {"I", "eyedropper (from the colour layer, else the intensity view)"},
          {"Alt (held, brush)", "pick the colour instead of painting"},
          {"Alt (held, region brush)", "pick the label under the cursor instead of painting"},
          {"Shift (held, stroke tool)", "straight stroke from the press to the cursor"},
          {"[ / ]", "brush size smaller / larger"},
          {"X", "swap primary and secondary colours"},
          {"Del / Backspace", "delete the selected strokes, or the last one"},
          {"Alt+[ / Alt+]", "thinner / wider selected strokes"},
          {"Ctrl+Z", "undo"},
          {"Ctrl+Shift+Z, Ctrl+Y", "redo"},
          {"Mouse wheel", "zoom about the cursor"},
          {"Middle drag, Space + drag", "pan"},
          {"F", "fit the exemplar to the canvas"},
          {"P", "painted preview: cycles side by side, off, painted"},
          {"1", "1:1 (one exemplar pixel per screen pixel)"},
          {"Left / Right arrows", "previous / next frame"},
          {"Ctrl+O", "open a project or scene"},
          {"Ctrl+S", "save"},
          {"Ctrl+Shift+S", "save as"},
          {"Ctrl+E", "export the shot"},
          {"Ctrl+Q", "quit"},
          {"F1", "this list of shortcuts"},
          {"Esc / Enter", "dismiss an error message; Esc closes a dialog"}};
}

}  // namespace plume::ui
