#include "ui/editor.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <imgui.h>

#include "features/feature_settings.h"
#include "project/train.h"
#include "ui/canvas.h"
#include "ui/layer_io.h"
#include "ui/style_panels.h"
#include "util/error.h"
#include "util/log.h"

namespace plume::ui {
namespace {


Image viewImage(const FeatureView& v) {
  Image img(v.width, v.height, 3);
  for (std::size_t i = 0; i < std::size_t(v.width) * v.height; ++i)
    for (int k = 0; k < 3; ++k) img.pixels[i * 3 + k] = float(v.rgba[i * 4 + k]) / 255.0f;
  return img;
}

std::string fileName(const std::filesystem::path& p) {
  const std::filesystem::path n = p.filename().empty() ? p.parent_path().filename() : p.filename();
  return n.string();
}

}  // namespace

Editor::Editor(GpuWorker* worker, std::function<void()> wake, AppConfig config)
    : wake_(wake), config_(std::move(config)), session_(wake), loop_(worker, wake), sequence_(worker, wake), preview_(worker) {
  session_.autosaveSeconds = config_.autosaveSeconds;
}

Editor::~Editor() = default;

// ---- per frame -----------------------------------------------------------------------------

void Editor::update(double dt) {
  showMessages(session_.poll());
  if (editor_.preview != shownMode_) {  // side by side lays out twice the width: fit again
    shownMode_ = editor_.preview;
    editor_.canvas.fitRequested = true;
  }
  if (Document* doc = session_.document()) {
    textures_.sync(doc->project(), doc->takeChanges());
    syncTools();
    reloadChangedLayers();
    session_.autosave(doc->liveEdit());
    loop_.setCompare(editor_.preview == PreviewMode::Compare);
    loop_.update(*doc, session_.features(), state_.frame, editor_.preview != PreviewMode::Off,
                 session_.scene() ? session_.scene()->fps : 24.0, &session_.draftFeatures());
    // The timeline waits while the artist waits: for an edit's retrain and preview (the frame in
    // flight is cancelled), and for an export.
    const LoopState ls = loop_.state();
    const bool loopBusy = ls == LoopState::Waiting || ls == LoopState::Training || ls == LoopState::Painting;
    if (ls == LoopState::Waiting || ls == LoopState::Training) sequence_.interrupt();  // an edit: a new style comes
    sequence_.update(*doc, session_.scene(), loop_.trained() ? loop_.trained()->style : nullptr, loop_.settings(),
                     loop_.styleSerial(),
                     editor_.preview != PreviewMode::Off && !export_ && !exportPending_ && !loopBusy);
    updateFrameStates();
    updateModelViews();
    state_.exemplarFrames.clear();
    for (const auto& e : doc->project().exemplars) state_.exemplarFrames.push_back(e.frame);
    state_.validationFrame = doc->project().validationFrame;
    requestFeatures();
  }
  if (session_.scene()) {
    advancePlayback(*session_.scene(), state_, dt);
    clampToScene(*session_.scene(), state_);
  }
  // The scene's density preview shows frames that are not exemplars.
  const Document* doc = session_.document();
  if (session_.scene() && (!doc || !doc->project().exemplar(state_.frame))) preview_.request(session_.scene(), state_.frame);
  preview_.poll();
  offerProject();
  fillExportDefaults();
  updateExport();
  if (wasSaving_ && !session_.saving()) {
    wasSaving_ = false;
    if (afterSave_ && doc && !doc->modified()) actions_.push_back(*afterSave_);
    afterSave_.reset();
  }
}

void Editor::fillExportDefaults() {
  const Document* doc = session_.document();
  if (!doc || editor_.exportSettingsFor || !session_.scene()) return;
  editor_.exportSettingsFor = true;
  ExportSettings& x = editor_.exportSettings;
  x.first = session_.scene()->frameStart;
  x.last = session_.scene()->frameEnd;
  x.out = doc->dir() / "render";
  x.mp4 = haveFfmpeg();
  if (const project::RenderSettings* r = projectRenderSettings()) x.canvasWidth = r->paint.canvasWidth;
}

void Editor::offerProject() {
  // A bare scene that has opened: offer once to make a project for it, beside the scene.
  if (!session_.bareScene() || !session_.scene() || offeredFor_ == session_.sceneSpec()) return;
  offeredFor_ = session_.sceneSpec();
  const std::string& spec = session_.sceneSpec();
  std::filesystem::path dir;
  if (spec.rfind("builtin:", 0) == 0) {
    std::string name = spec.substr(8, spec.find('?') == std::string::npos ? std::string::npos : spec.find('?') - 8);
    dir = std::filesystem::current_path() / (name + "-project");
  } else {
    const std::filesystem::path p = std::filesystem::absolute(spec);
    dir = (std::filesystem::is_directory(p) ? p.parent_path() / (p.filename().string() + "-project")
                                            : p.parent_path() / (p.stem().string() + "-project"));
  }
  editor_.pathInput = dir.lexically_normal().string();
  editor_.dialog = PathDialog::NewProject;
}

void Editor::requestFeatures() {
  const Document* doc = session_.document();
  // The current exemplar first (its view first of all), then the others.
  if (doc->project().exemplar(state_.frame)) session_.features().request(state_.frame, editor_.view);
  for (const auto& e : doc->project().exemplars) session_.features().request(e.frame);
  // Kept within the store's memory budget: the exemplars and the current frame stay loaded.
  std::set<int> pinned = {state_.frame};
  for (const auto& e : doc->project().exemplars) pinned.insert(e.frame);
  session_.features().pin(std::move(pinned));
  // Another frame painted needs its draft features (computed in the background when missing).
  if (editor_.preview != PreviewMode::Off && session_.scene() && !doc->project().exemplar(state_.frame)) {
    session_.draftFeatures().pin({state_.frame});
    session_.draftFeatures().request(state_.frame);
  }
}

void Editor::draw() {
  const MenuModel model = menuModel();
  drawMainMenu(model, editor_, actions_);
  const EditorLayout layout = computeEditorLayout(ImGui::GetIO().DisplaySize, ImGui::GetFrameHeight());
  Document* doc = session_.document();

  const std::optional<int> validation = doc ? doc->project().validationFrame : std::nullopt;
  const SelectionPlotModel plot = doc ? selectionPlotModel(doc->project().selection) : SelectionPlotModel{};
  drawGalleryPanel(galleryItems(), model, validation, state_, actions_, layout.gallery, &plot);

  CanvasContent content = canvasContent();
  const bool exemplarShown = content.exemplar != nullptr;
  const bool previewShown = editor_.preview != PreviewMode::Off && content.frameWidth > 0;
  if (!exemplarShown && !previewShown && session_.scene() && doc) {
    const ViewportView view{.densityTexture = preview_.texture() ? imguiTexture(*preview_.texture()) : nullptr,
                            .summary = preview_.summary(),
                            .busy = preview_.busy(),
                            .error = preview_.error()};
    drawViewportPanel(*session_.scene(), state_, view, layout.canvas);
  } else {
    drawCanvasPanel(content, editor_, doc, layout.canvas);
  }
  shownView_ = content.view && content.viewTexture ? content.view->name : std::string();

  drawToolsPanel(toolsModel(), editor_, actions_, layout.tools);
  StylePanelModel styleModel{.state = loop_.state(),
                             .error = displayText(loop_.error()),
                             .trained = loop_.trained(),
                             .timings = &loop_.timings(),
                             .projectOpen = doc != nullptr};
  if (doc) {
    styleModel.style = &doc->project().style;
    styleModel.validationFrame = doc->project().validationFrame;
    styleModel.validation = loop_.validation();
    styleModel.snapshot = loop_.snapshot();
    styleModel.settings = projectRenderSettings();
    styleModel.fps = session_.scene() ? session_.scene()->fps : 24.0;
    const scene::Scene& ts = timelineScene();
    styleModel.command = fmt::format("plume-cli render '{}' --frames {}:{} --out '{}'", doc->dir().string(),
                                     ts.frameStart, ts.frameEnd, (doc->dir() / "render").string());
  }
  drawStylePanel(styleModel, editor_, actions_, layout.style);
  drawTimelinePanel(timelineScene(), state_, layout.timeline);
  std::string right;
  for (const std::string& a : session_.activity()) right += (right.empty() ? "" : "  |  ") + a;
  if (const std::string a = sequence_.activity(); !a.empty()) right += (right.empty() ? "" : "  |  ") + a;
  if (export_) {
    const JobProgress p = export_->progress();
    right += fmt::format("{}exporting frames {}-{}: {} {:.0f}%, {:.0f} s left", right.empty() ? "" : "  |  ",
                         export_->settings().first, export_->settings().last, p.stage, 100.0 * p.fraction,
                         export_->remaining());
  } else if (exportPending_) {
    right += std::string(right.empty() ? "" : "  |  ") + "export: training the style first";
  }
  if (right.empty()) right = doc ? (doc->modified() ? "modified" : "saved") : "";
  drawStatusBar(hoverText().empty() ? state_.status : hoverText(), right, layout.status);
  drawPathDialog(model, editor_, actions_);
  drawUnsavedPrompt(model, editor_, actions_);
  drawRecoveryPrompt(model, actions_);
  drawFromRenderPrompt(editor_, actions_);
  drawHelp(editor_);
  drawErrorModal(state_);
  handleShortcuts(model, editor_, actions_);
  if (!ImGui::GetIO().WantTextInput && session_.scene()) {
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow))) stepFrame(*session_.scene(), state_, -1);
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow))) stepFrame(*session_.scene(), state_, +1);
  }
}

bool Editor::animating() const {
  return export_ != nullptr || exportPending_.has_value() || state_.playing || session_.busy() || preview_.busy() || editor_.tools.currentTool().active() ||
         editor_.canvas.panning || (loop_.state() != LoopState::Idle && loop_.state() != LoopState::Failed);
}

bool Editor::idle() const {
  const bool loopIdle = loop_.state() == LoopState::Idle || loop_.state() == LoopState::Failed;
  return !session_.busy() && !preview_.busy() && actions_.empty() && !afterSave_ && loopIdle && !export_ &&
         !exportPending_;
}

std::optional<std::filesystem::path> Editor::takeScreenshotRequest() {
  auto s = screenshot_;
  screenshot_.reset();
  return s;
}

std::string Editor::windowTitle() const {
  if (const Document* doc = session_.document())
    return fmt::format("Plume - {}{}", fileName(doc->dir()), doc->modified() ? " *" : "");
  if (!session_.sceneSpec().empty()) return "Plume - " + session_.sceneSpec();
  return "Plume";
}

bool Editor::sequenceDone(int frames) const {
  const auto& scene = session_.scene();
  if (!scene || !loop_.trained()) return false;
  const int last = frames > 0 ? std::min(scene->frameEnd, scene->frameStart + frames - 1) : scene->frameEnd;
  for (int f = scene->frameStart; f <= last; ++f)
    if (sequence_.state(f) != FrameState::Coherent) return false;
  return true;
}

namespace {

json::Json checksums(const std::vector<std::pair<int, std::uint64_t>>& previews) {
  json::Json list = json::Json::array();
  for (const auto& [frame, hash] : previews) list.push_back({{"frame", frame}, {"checksum", fmt::format("{:016x}", hash)}});
  return list;
}

}  // namespace

json::Json Editor::timings() const {
  json::Json views = json::Json::object();
  for (const auto& [frame, s] : firstViewSeconds_) views[std::to_string(frame)] = s;
  json::Json latencies = json::Json::array();
  for (double s : session_.jobLatencies()) latencies.push_back(1000.0 * s);
  return {{"recovery_offer", session_.recoveryOffer().value_or("")},
          {"recovered_revision", session_.recoveredRevision()},
          {"first_view_seconds", views},
          {"job_to_ui_ms", latencies},
          {"retrain_seconds", loop_.timings().retrainSeconds},
          {"edit_to_preview_seconds", loop_.timings().editToPreview},
          {"edit_to_preview_parts", [&] {
             json::Json list = json::Json::array();
             for (const EditBreakdown& b : loop_.timings().editBreakdown)
               list.push_back({{"total", b.total}, {"to_retrain", b.toRetrain}, {"retrain", b.retrain},
                               {"to_preview", b.toPreview}, {"queued", b.queued}, {"transfer", b.transfer},
                               {"strokes", b.strokes}, {"paint", b.paint}, {"to_screen", b.toScreen}});
             return list;
           }()},
          {"export_seconds", lastExportSeconds_},
          {"sequence_frames_per_second", sequence_.framesPerSecond()},
          {"previews", checksums(loop_.timings().previews)},
          {"snapshot_previews", checksums(loop_.timings().snapshotPreviews)}};
}

// ---- models for the panels -----------------------------------------------------------------

MenuModel Editor::menuModel() const {
  MenuModel m;
  const Document* doc = session_.document();
  m.projectOpen = doc != nullptr;
  m.bareScene = session_.bareScene();
  m.busy = session_.opening() || session_.creating();
  m.recent = config_.recent;
  m.recentPlaces = config_.recentPlaces;
  m.frame = state_.frame;
  m.canAddExemplar = doc && session_.scene();
  m.exporting = export_ != nullptr || exportPending_.has_value();
  m.recoveryOffer = session_.recoveryOffer().value_or("");
  if (doc) {
    m.modified = doc->modified();
    m.projectName = fileName(doc->dir());
    m.projectDir = doc->dir().string();
    if (const Command* c = doc->history().undoTop()) m.undoLabel = c->label();
    if (const Command* c = doc->history().redoTop()) m.redoLabel = c->label();
    m.frameIsExemplar = doc->project().exemplar(state_.frame) != nullptr;
  }
  return m;
}

std::vector<GalleryItem> Editor::galleryItems() {
  std::vector<GalleryItem> items;
  const Document* doc = session_.document();
  if (!doc) return items;
  for (const auto& e : doc->project().exemplars) {
    GalleryItem it{.frame = e.frame, .width = e.width, .height = e.height};
    it.validation = doc->project().validationFrame == e.frame;
    it.strokes = e.strokes.size();
    it.painted = !e.color.empty();
    if (const auto* t = textures_.layer(doc->project(), e.frame, LayerKind::Color)) it.color = imguiTexture(*t);
    if (const LoadedFrame* f = session_.features().frame(e.frame)) {
      auto v = f->views.find(editor_.view);
      if (v == f->views.end()) v = f->views.begin();
      it.view = imguiTexture(*textures_.view(e.frame, *v->second));
    } else if (const std::string err = session_.features().error(e.frame); !err.empty()) {
      it.note = displayText("features: " + err.substr(0, 60));
    } else {
      it.note = "loading features";
    }
    items.push_back(std::move(it));
  }
  return items;
}

const Image* Editor::intensityImage(int frame) {
  auto it = intensityImages_.find(frame);
  if (it != intensityImages_.end()) return &it->second;
  const LoadedFrame* f = session_.features().frame(frame);
  if (!f || !f->views.count("intensity")) return nullptr;
  return &intensityImages_.emplace(frame, viewImage(*f->views.at("intensity"))).first->second;
}

CanvasContent Editor::canvasContent() {
  CanvasContent c;
  c.frame = state_.frame;
  Document* doc = session_.document();
  if (!doc) {
    std::string activity;
    for (const std::string& a : session_.activity()) activity += (activity.empty() ? "" : "\n") + a;
    c.message = !activity.empty()        ? activity
                : session_.bareScene()   ? "This scene has no project yet: File > Make a project for this scene"
                                         : "Open a project: File > Open (Ctrl+O)";
    return c;
  }
  c.exemplar = doc->project().exemplar(state_.frame);
  previewContent(c);
  if (!c.exemplar) {
    c.message = fmt::format("Frame {} is not an exemplar. Pick one in the gallery, or add this frame.", state_.frame);
    return c;
  }
  if (const auto* t = textures_.layer(doc->project(), state_.frame, LayerKind::Color)) c.colorTexture = imguiTexture(*t);
  if (const auto* t = textures_.layer(doc->project(), state_.frame, LayerKind::Mask)) c.maskTexture = imguiTexture(*t);
  if (const auto* t = textures_.layer(doc->project(), state_.frame, LayerKind::Regions))
    c.regionsTexture = imguiTexture(*t);
  if (const LoadedFrame* f = session_.features().frame(state_.frame)) {
    auto it = f->views.find(editor_.view);
    if (it != f->views.end()) {
      c.view = it->second.get();
      c.viewTexture = imguiTexture(*textures_.view(state_.frame, *c.view));
    }
    c.features = f->features.get();
    if (isModelView(editor_.view) && modelViews_ && modelViews_->frame == state_.frame) {
      const auto mv = modelViews_->views.find(editor_.view);
      if (mv != modelViews_->views.end()) {
        c.view = mv->second.get();
        c.viewTexture = imguiTexture(*textures_.view(state_.frame, *c.view, modelViews_->version));
        c.features = modelViews_->fields.get();
      }
    }
    c.pickFallback = intensityImage(state_.frame);
    if (!firstViewSeconds_.count(state_.frame)) firstViewSeconds_[state_.frame] = f->loadSeconds;
  }
  return c;
}

std::vector<std::pair<std::string, std::string>> Editor::hoverValues() const {
  std::vector<std::pair<std::string, std::string>> out;
  const LoadedFrame* f = session_.features().frame(state_.frame);
  if (!editor_.hoverPixel || !f || !f->features) return out;
  const features::FrameFeatures& ff = *f->features;
  const glm::ivec2 p = *editor_.hoverPixel;
  if (p.x >= ff.width || p.y >= ff.height) return out;
  const std::size_t i = std::size_t(p.y) * ff.width + p.x;
  for (const auto& [name, values] : ff.channels) {
    const auto dot = name.rfind('.');
    if (dot == std::string::npos)
      out.emplace_back(name, fmt::format("{:.4g}", values[i]));
    else if (name.substr(dot) == ".x" && ff.has(name.substr(0, dot) + ".y"))
      out.emplace_back(name.substr(0, dot),
                       fmt::format("({:.3f}, {:.3f})", values[i], ff.channel(name.substr(0, dot) + ".y")[i]));
  }
  return out;
}

const project::RenderSettings* Editor::projectRenderSettings() {
  const Document* doc = session_.document();
  if (!doc) return nullptr;
  const std::string key = doc->project().style.dump();
  if (key != renderSettingsOf_) {
    renderSettingsOf_ = key;
    try {
      renderSettings_ = project::renderSettingsFor(doc->project(), session_.scene() ? session_.scene()->fps : 24.0, {});
    } catch (const std::exception&) {
      renderSettings_.reset();  // the Style window shows the loop's error
    }
  }
  return renderSettings_ ? &*renderSettings_ : nullptr;
}

void Editor::updateModelViews() {
  if (modelJob_ && modelJob_->done()) {
    try {
      modelViews_ = modelJob_->take();
    } catch (const std::exception& e) {
      log::warn("model views: {}", e.what());
    }
    modelJob_.reset();
  }
  const PaintedPreview* p = loop_.preview(state_.frame);
  if (modelJob_ || !p || !p->attributes) return;
  if (modelViews_ && modelViews_->frame == state_.frame && modelViews_->version == p->checksum) return;
  std::vector<float> mask;
  if (const LoadedFrame* f = session_.features().frame(state_.frame); f && f->features && f->features->has("mask"))
    mask = f->features->channel("mask");
  modelJob_ = std::make_unique<Job<ModelViews>>(
      "model views",
      [frame = state_.frame, version = p->checksum, attributes = p->attributes, mask = std::move(mask)](
          const RunContext&) { return makeModelViews(frame, version, *attributes, mask); },
      wake_);
}

void Editor::updateFrameStates() {
  const scene::Scene& s = timelineScene();
  state_.frameStates.assign(std::size_t(std::max(0, s.frameEnd - s.frameStart + 1)), std::uint8_t(FrameState::None));
  for (int f = s.frameStart; f <= s.frameEnd; ++f) {
    FrameState st = sequence_.state(f);
    const PaintedPreview* q = loop_.preview(f);
    if (st != FrameState::Coherent && q && loop_.trained() && q->revision == loop_.trained()->revision)
      st = FrameState::Quick;
    else if (st == FrameState::None && q)
      st = FrameState::Stale;
    state_.frameStates[std::size_t(f - s.frameStart)] = std::uint8_t(st);
  }
}

void Editor::snapshotContent(CanvasContent& c) {
  const StyleSnapshot* a = loop_.snapshot();
  const PaintedPreview* p = a ? loop_.snapshotPreview(state_.frame) : nullptr;
  if (p) {
    c.snapshotTexture = imguiTexture(p->texture);
    c.snapshotNote = fmt::format("A: {}, {} strokes", paint::paintStyleName(a->settings.paint.style), p->strokes);
  } else {
    c.snapshotNote = a ? "A: painting..." : "no style kept as A (Style window: Keep as A)";
  }
}

void Editor::previewContent(CanvasContent& c) {
  if (editor_.preview == PreviewMode::Off) return;
  if (const LoadedFrame* f = session_.features().frame(state_.frame); f && f->features) {
    c.frameWidth = f->features->width;
    c.frameHeight = f->features->height;
  } else if (const LoadedFrame* d = session_.draftFeatures().frame(state_.frame); d && d->features) {
    // A draft frame is laid out at the project's size (its exemplars'), as the frames around it.
    const Document* doc = session_.document();
    const int width = doc && !doc->project().exemplars.empty() ? doc->project().exemplars.front().width
                                                              : d->features->width;
    c.frameWidth = width;
    c.frameHeight = int(std::lround(double(d->features->height) * width / d->features->width));
  }
  if (editor_.preview == PreviewMode::Compare) snapshotContent(c);
  const PaintedPreview* p = loop_.preview(state_.frame);
  const TrainedStyle* t = loop_.trained();
  const bool quickCurrent = p && t && p->revision == t->revision;
  // The coherent frame replaces the quick preview once it is painted with the current style.
  if (const gpu::Texture2D* seq = sequence_.frame(state_.frame); seq && (sequence_.current(state_.frame) || !p)) {
    c.previewTexture = imguiTexture(*seq);
    c.previewStale = !sequence_.current(state_.frame);
    c.previewNote = fmt::format("{}timeline: painted in sequence{}", editor_.preview == PreviewMode::Compare ? "B: " : "",
                                c.previewStale ? " (older style)" : "");
    if (c.frameWidth == 0) {
      c.frameWidth = seq->width();
      c.frameHeight = seq->height();
    }
    return;
  }
  (void)quickCurrent;
  if (p) {
    c.previewTexture = imguiTexture(p->texture);
    c.previewStale = !t || p->revision != t->revision;  // (new render settings repaint it too)
    const Document* doc = session_.document();
    const bool draft = doc && !doc->project().exemplar(state_.frame);
    c.previewNote = fmt::format("{}painted{}: {} strokes, {:.2f} s (transfer {:.2f}, strokes {:.2f}, paint {:.2f})",
                                editor_.preview == PreviewMode::Compare ? "B: " : "",
                                draft ? " from draft features" : "", p->strokes,
                                p->transferSeconds + p->strokeSeconds + p->paintSeconds, p->transferSeconds,
                                p->strokeSeconds, p->paintSeconds);
  } else if (loop_.state() == LoopState::Failed) {
    c.previewNote = displayText(loop_.error().substr(0, 120));
  } else if (!t) {
    c.previewNote = loop_.state() == LoopState::Idle ? "paint a colour layer and strokes to see the style"
                                                     : "training the style...";
  } else {
    c.previewNote = c.frameWidth > 0 ? "painting..." : "loading the frame's features...";
  }
}

std::string Editor::hoverText() const {
  if (!editor_.hoverPixel) return {};
  const glm::ivec2 p = *editor_.hoverPixel;
  std::string s = fmt::format("frame {}  x {} y {}", state_.frame, p.x, p.y);
  const LoadedFrame* f = session_.features().frame(state_.frame);
  if (!f || !f->features) return s;
  const features::FrameFeatures& ff = *f->features;
  if (p.x >= ff.width || p.y >= ff.height) return s;
  const std::size_t i = std::size_t(p.y) * ff.width + p.x;
  if (ff.has(editor_.view)) s += fmt::format("  [{} {:.4g}]", editor_.view, ff.channel(editor_.view)[i]);
  for (const auto& [name, values] : ff.channels) {
    if (name.size() > 2 && name.substr(name.size() - 2) == ".y") continue;
    if (name.size() > 2 && name.substr(name.size() - 2) == ".x") {
      const std::string base = name.substr(0, name.size() - 2);
      s += fmt::format("  {} ({:.2f}, {:.2f})", base, values[i], ff.channel(base + ".y")[i]);
    } else {
      s += fmt::format("  {} {:.3g}", name, values[i]);
    }
  }
  return s;
}

const scene::Scene& Editor::timelineScene() {
  if (session_.scene()) return *session_.scene();
  if (!rangeScene_) rangeScene_ = std::make_shared<scene::Scene>();
  rangeScene_->frameStart = state_.exemplarFrames.empty() ? 1 : state_.exemplarFrames.front();
  rangeScene_->frameEnd = state_.exemplarFrames.empty() ? 1 : state_.exemplarFrames.back();
  return *rangeScene_;
}

// ---- actions -------------------------------------------------------------------------------

void Editor::showMessages(const std::vector<SessionMessage>& messages) {
  for (const SessionMessage& m : messages) {
    if (m.error) {
      reportError(state_, m.title, m.text);
      state_.status = m.title;
      afterSave_.reset();
      if (editor_.dialog == PathDialog::SaveAs) editor_.dialogMessage = m.text;
    } else {
      state_.status = displayText(m.text);
      if (m.text.rfind("opened ", 0) == 0 && session_.document()) documentOpened();
      if (m.text.rfind("saved ", 0) == 0 && editor_.dialog == PathDialog::SaveAs) {
        editor_.dialog = PathDialog::None;
        addRecent(config_, session_.document()->dir().string());
      }
    }
  }
}

void Editor::documentOpened() {
  textures_.clear();
  watcher_.clear();
  loop_.reset(session_.document()->dir());
  sequence_.reset();
  intensityImages_.clear();
  firstViewSeconds_.clear();
  const Document* doc = session_.document();
  state_ = AppState{};
  state_.status = "opened " + doc->dir().string();
  if (!doc->project().exemplars.empty()) state_.frame = doc->project().exemplars.front().frame;
  editor_.canvas.fitRequested = true;
  editor_.selection.clear();
  lastTool_ = editor_.tools.current;  // opening with the region brush chosen makes no label
  editor_.editingLabel = -1;
  editor_.currentLabel = 0;
  editor_.exportSettingsFor = false;
  addRecent(config_, doc->dir().string());
}

void Editor::addExemplar(int frame) {
  Document* doc = session_.document();
  if (!doc || !session_.scene() || doc->project().exemplar(frame)) return;
  const scene::Scene& scene = *session_.scene();
  if (frame < scene.frameStart || frame > scene.frameEnd) {
    reportError(state_, "Cannot add the exemplar",
                fmt::format("frame {} is outside the scene's range {}–{}", frame, scene.frameStart, scene.frameEnd));
    return;
  }
  const features::FeatureRunOptions o = project::projectFeatureOptions(doc->dir(), doc->project(), {frame});
  const scene::Camera cam = features::featureCamera(scene, frame, o.settings);
  learn::ExemplarAnnotation e;
  e.frame = frame;
  e.width = cam.width;
  e.height = cam.height;
  doc->execute(std::make_unique<ExemplarEdit>(std::move(e), true));
  state_.frame = frame;
}

void Editor::dispatch(const Action& action) { actions_.push_back(action); }

bool Editor::askFirst(const Action& a, PendingAction pending) {
  const Document* doc = session_.document();
  const bool exporting = export_ && !export_->done();
  if (a.confirmed || !((doc && doc->modified()) || (exporting && pending == PendingAction::Quit))) return false;
  editor_.pending = pending;
  editor_.pendingPath = a.kind == ActionKind::Open ? a.path : std::string();
  return true;
}

void Editor::openPath(const std::string& path) {
  editor_.dialog = PathDialog::None;
  loop_.reset();
  sequence_.reset();
  session_.open(path);
  textures_.clear();
  state_.status = "opening " + path;
  if (!isProjectFolder(path)) addRecent(config_, path);
}

void Editor::startSave(std::optional<std::filesystem::path> dir) {
  if (!session_.document()) return;
  if (dir) {
    if (const std::string why = saveAsRefusal(*dir); !why.empty()) {
      editor_.dialogMessage = why;
      return;
    }
  }
  session_.save(std::move(dir));
  wasSaving_ = true;
}

void Editor::makeProject(const std::string& dir) {
  project::NewProjectOptions o;
  o.width = editor_.newProjectWidth;
  o.featureQuality = std::array{"draft", "standard", "reference"}[std::clamp(editor_.newProjectQuality, 0, 2)];
  editor_.dialog = PathDialog::None;
  session_.createProject(session_.sceneSpec(), dir, o);
}

void Editor::layerFile(const Action& a) {
  Document* doc = session_.document();
  const std::string name = a.value.is_string() ? a.value.get<std::string>() : "colour";
  const LayerKind kind = name == "mask" ? LayerKind::Mask : name == "regions" ? LayerKind::Regions : LayerKind::Color;
  try {
    if (!doc || !doc->project().exemplar(a.frame))
      throw InputError(fmt::format("frame {} is not an exemplar", a.frame), {.frame = a.frame});
    if (a.kind == ActionKind::ImportLayer) {
      doc->execute(importLayerCommand(doc->project(), a.frame, kind, a.path));
      state_.status = fmt::format("imported the {} layer of frame {} from {} (reloaded when the file changes)",
                                  layerName(kind), a.frame, a.path);
      watcher_.link(a.frame, kind, a.path);
    } else {
      exportLayer(layerImage(*doc->project().exemplar(a.frame), kind), kind, a.path);
      state_.status = fmt::format("exported the {} layer of frame {} to {}: paint on it elsewhere, Plume reloads it",
                                  layerName(kind), a.frame, a.path);
      watcher_.link(a.frame, kind, a.path);
    }
    editor_.dialog = PathDialog::None;
  } catch (const Error& e) {
    editor_.dialogMessage = displayText(e.what());
    if (editor_.dialog == PathDialog::None)  // from a replay: no dialog to say it in
      reportError(state_, a.kind == ActionKind::ImportLayer ? "Could not import the layer" : "Could not export the layer",
                  displayText(e.what()));
  }
}

void Editor::closeProject() {
  watcher_.clear();
  loop_.reset();
  sequence_.reset();
  session_.close();
  textures_.clear();
  state_ = AppState{};
}

void Editor::requestExport() {
  Document* doc = session_.document();
  if (!doc) return;
  if (!exportPending_ && !export_ && !afterSave_) exportRequestedAt_ = std::chrono::steady_clock::now();
  if (doc->modified()) {  // the export renders the saved project: save first, then go on
    startSave(std::nullopt);
    if (wasSaving_) afterSave_ = Action{.kind = ActionKind::Export, .confirmed = true};
    return;
  }
  exportPending_ = editor_.exportSettings;
  const TrainedStyle* t = loop_.trained();
  if (!t || !t->selected || t->revision != doc->annotationRevision()) loop_.requestSelection();
  state_.status = "export: training the style with feature selection first";
}

void Editor::updateExport() {
  const Document* doc = session_.document();
  if (exportPending_ && doc) {
    const TrainedStyle* t = loop_.trained();
    if (loop_.state() == LoopState::Failed) {
      reportError(state_, "Cannot export", "the style does not train: " + loop_.error());
      exportPending_.reset();
    } else if (loop_.state() == LoopState::Idle && !t) {
      reportError(state_, "Cannot export", "nothing is painted yet: paint a colour layer and strokes on an exemplar");
      exportPending_.reset();
    } else if (t && t->selected && t->revision == doc->annotationRevision() && loop_.state() == LoopState::Idle) {
      export_ = std::make_unique<ExportJob>(doc->dir(), t->style, *exportPending_, wake_);
      exportPending_.reset();
    }
  }
  if (export_ && export_->done()) {
    const int code = export_->exitCode();
    if (code == 0)
      state_.status = "exported to " + export_->settings().out.string();
    else if (export_->cancelled())
      state_.status = "export cancelled";
    else {
      reportError(state_, "The export failed",
                  fmt::format("plume-cli render exited with {}:\n{}", code, export_->error()));
      log::error("export failed ({}): {}", code, export_->error());
    }
    log::info("export finished ({}) in {:.1f} s", code, export_->elapsed());
    lastExportSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - exportRequestedAt_).count();
    export_.reset();
  }
}

void Editor::perform(const Action& a) {
  const bool pathAction = a.kind == ActionKind::Open || a.kind == ActionKind::SaveAs || a.kind == ActionKind::NewProject ||
                          a.kind == ActionKind::ImportLayer || a.kind == ActionKind::ExportLayer;
  if (pathAction && !a.path.empty()) addRecentPlace(config_, a.path);
  Document* doc = session_.document();
  const bool dragging = editor_.tools.currentTool().active();
  switch (a.kind) {
    case ActionKind::Open:
      if (!askFirst(a, PendingAction::Open)) openPath(a.path);
      break;
    case ActionKind::Save: startSave(std::nullopt); break;
    case ActionKind::SaveAs: startSave(std::filesystem::path(a.path)); break;
    case ActionKind::NewProject: makeProject(a.path); break;
    case ActionKind::Close:
      if (!askFirst(a, PendingAction::Open)) closeProject();
      break;
    case ActionKind::Quit:
      if (!askFirst(a, PendingAction::Quit)) editor_.quit = true;
      break;
    case ActionKind::Undo:
      if (doc && !dragging) doc->undo();
      break;
    case ActionKind::Redo:
      if (doc && !dragging) doc->redo();
      break;
    case ActionKind::DeleteStroke:
      if (doc && !dragging) deleteStrokes(*doc, state_.frame, &editor_.selection);
      break;
    case ActionKind::AddExemplar: addExemplar(a.frame); break;
    case ActionKind::RemoveExemplar:
      if (doc && doc->project().exemplar(a.frame)) doc->execute(ExemplarEdit::remove(doc->project(), a.frame));
      break;
    case ActionKind::CancelJobs: session_.cancelOpening(); break;
    case ActionKind::SelectFeatures: loop_.requestSelection(); break;
    case ActionKind::Export: requestExport(); break;
    case ActionKind::CancelExport:
      exportPending_.reset();
      if (export_) export_->cancel();
      break;
    case ActionKind::SetStyle:
      if (doc) doc->execute(std::make_unique<StyleEdit>(doc->project().style, a.value, a.path));
      break;
    case ActionKind::ImportLayer:
    case ActionKind::ExportLayer: layerFile(a); break;
    case ActionKind::RestoreRecovery:
      try {
        session_.restoreRecovery();
        if (session_.document()) documentOpened();
        state_.status = "restored the unsaved work: save it to keep it";
      } catch (const std::exception& e) {
        reportError(state_, "Could not restore the unsaved work", displayText(e.what()));
      }
      break;
    case ActionKind::DiscardRecovery: session_.discardRecovery(); break;
    case ActionKind::KeepSnapshot:
      if (doc && loop_.takeSnapshot(*doc)) editor_.preview = PreviewMode::Compare;
      break;
    case ActionKind::AddLabel:
    case ActionKind::RenameLabel:
    case ActionKind::RecolorLabel:
    case ActionKind::RemoveLabel:
    case ActionKind::AddSwatch:
    case ActionKind::RemoveSwatch:
    case ActionKind::SetSelectionWidth:
    case ActionKind::StartFromRender:
      if (!dragging) toolAction(a);
      break;
    case ActionKind::DropSnapshot:
      loop_.dropSnapshot();
      if (editor_.preview == PreviewMode::Compare) editor_.preview = PreviewMode::SideBySide;
      break;
  }
}

void Editor::act() {
  std::vector<Action> queued;
  queued.swap(actions_);
  for (std::size_t i = 0; i < queued.size(); ++i) {
    try {
      perform(queued[i]);
      // Save chosen in the unsaved-changes prompt: what was pending follows once the save has
      // succeeded (update()), and not at all when it failed.
      if (queued[i].kind == ActionKind::Save && wasSaving_ && i + 1 < queued.size() && queued[i + 1].confirmed)
        afterSave_ = queued[++i];
    } catch (const std::exception& e) {
      log::error("{}", e.what());
      reportError(state_, "That did not work", e.what());
    }
  }
}

}  // namespace plume::ui
