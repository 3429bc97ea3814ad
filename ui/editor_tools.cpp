// The Editor's part for the toolbox (issue 14): the tools panel's model, keeping the tools' state
// valid as the project changes, and the actions on labels, swatches, the stroke selection and
// "start from the render".
#include <algorithm>

#include <fmt/format.h>

#include "features/feature_run.h"
#include "learn/exemplar_from_render.h"
#include "project/train.h"
#include "ui/editor.h"
#include "ui/layer_io.h"
#include "ui/palette.h"
#include "util/error.h"
#include "util/log.h"

namespace plume::ui {
namespace {

glm::vec3 colorOf(const json::Json& j) {
  const auto c = j.get<std::vector<float>>();
  if (c.size() != 3) throw InputError("a colour is [r, g, b]");
  for (float v : c)
    if (!(v >= 0.0f && v <= 1.0f)) throw InputError(fmt::format("colour component {} is outside [0, 1]", v));
  return {c[0], c[1], c[2]};
}

/// Executes `command` when there is one; false when there is none (nothing to do).
bool run(Document& doc, std::unique_ptr<Command> command) {
  if (!command) return false;
  doc.execute(std::move(command));
  return true;
}

}  // namespace

ToolsModel Editor::toolsModel() const {
  ToolsModel m;
  m.frame = state_.frame;
  if (const LoadedFrame* f = session_.features().frame(state_.frame)) m.views = f->names;
  if (modelViews_ && modelViews_->frame == state_.frame)
    m.views.insert(m.views.end(), modelViewNames().begin(), modelViewNames().end());
  if (const Document* doc = session_.document()) {
    m.history = &doc->history();
    m.labels = &doc->project().labels;
    m.swatches = &doc->project().swatches;
    if (const auto* e = doc->project().exemplar(state_.frame)) {
      m.exemplar = true;
      m.hasColor = !e->color.empty();
      m.hasMask = !e->mask.empty();
      m.hasRegions = !e->regions.empty();
      m.strokes = e->strokes.size();
      m.selectionWidth = selectionWidth(*e, editor_.selection);
    }
  }
  m.values = hoverValues();
  return m;
}

void Editor::syncTools() {
  Document* doc = session_.document();
  if (selectionFrame_ != state_.frame) editor_.selection.clear();  // a selection belongs to its frame
  selectionFrame_ = state_.frame;
  const learn::ExemplarAnnotation* e = doc ? doc->project().exemplar(state_.frame) : nullptr;
  const int strokes = e ? int(e->strokes.size()) : 0;
  std::erase_if(editor_.selection, [&](int i) { return i < 0 || i >= strokes; });  // after an undo
  if (!doc) return;
  const auto& labels = doc->project().labels;
  // The region brush needs a label: choosing it in a project without labels makes one (once per
  // choice, so undoing that label does not bring it back).
  const bool chosen = editor_.tools.current == ToolKind::Region && lastTool_ != ToolKind::Region;
  lastTool_ = editor_.tools.current;
  if (chosen && labels.empty()) {
    run(*doc, addLabel(doc->project(), {.name = "region 1", .color = nextLabelColor(doc->project())}));
    state_.status = "made the region label 'region 1' (rename it in the tools panel)";
  }
  editor_.currentLabel = labels.empty() ? 0 : std::clamp(editor_.currentLabel, 0, int(labels.size()) - 1);
  if (!labels.empty()) editor_.brush.labelColor = labels[std::size_t(editor_.currentLabel)].color;
}

void Editor::toolAction(const Action& a) {
  Document* doc = session_.document();
  if (!doc) return;
  const project::Project& p = doc->project();
  switch (a.kind) {
    case ActionKind::AddLabel: {
      project::RegionLabel l{.name = fmt::format("region {}", p.labels.size() + 1), .color = nextLabelColor(p)};
      if (a.value.is_object()) {
        l.name = a.value.value("name", l.name);
        if (a.value.contains("color")) l.color = colorOf(a.value["color"]);
      }
      if (!run(*doc, addLabel(p, l))) throw InputError(fmt::format("another label has the colour of '{}'", l.name));
      editor_.currentLabel = int(doc->project().labels.size()) - 1;
      break;
    }
    case ActionKind::RenameLabel: run(*doc, renameLabel(p, a.frame, a.path)); break;
    case ActionKind::RecolorLabel:
      if (!run(*doc, recolorLabel(p, a.frame, colorOf(a.value))) && a.frame >= 0 && a.frame < int(p.labels.size()))
        state_.status = "that colour is another label's: labels keep distinct colours";
      break;
    case ActionKind::RemoveLabel: run(*doc, removeLabel(p, a.frame)); break;
    case ActionKind::AddSwatch: run(*doc, addSwatch(p, colorOf(a.value))); break;
    case ActionKind::RemoveSwatch: run(*doc, removeSwatch(p, a.frame)); break;
    case ActionKind::SetSelectionWidth: {
      const learn::ExemplarAnnotation* e = p.exemplar(state_.frame);
      if (!e || editor_.selection.empty()) break;
      const float width = a.value.is_object() ? selectionWidth(*e, editor_.selection) * a.value.value("scale", 1.0f)
                                              : a.value.get<float>();
      setSelectionWidth(*doc, state_.frame, editor_.selection, std::clamp(width, 0.5f, 1024.0f));
      break;
    }
    case ActionKind::StartFromRender: startFromRender(a.frame, a.confirmed); break;
    default: throw InternalError("not a tool action");
  }
}

void Editor::startFromRender(int frame, bool confirmed) {
  Document* doc = session_.document();
  const learn::ExemplarAnnotation* e = doc ? doc->project().exemplar(frame) : nullptr;
  if (!e) return;
  const bool painted = !e->color.empty() || !e->mask.empty() || !e->strokes.empty();
  if (painted && !confirmed) {
    editor_.confirmFromRender = frame;  // the prompt asks, then dispatches again, confirmed
    return;
  }
  const LoadedFrame* f = session_.features().frame(frame);
  if (!f || !f->features || !f->stats) {
    state_.status = fmt::format("the features of frame {} are still loading: try again in a moment", frame);
    return;
  }
  const auto channels = features::standardizedFrame(*f->features, *f->stats);
  const glm::vec3 background = session_.scene() ? glm::vec3(session_.scene()->background) : glm::vec3(0.0f);
  const learn::RenderedFrame rendered = project::renderedFrame(*f->features, background);
  // One exposure for the exemplars, as plume-cli exemplar-from-render chooses it: over every
  // exemplar frame whose features are loaded.
  std::vector<learn::RenderedFrame> others;
  for (const auto& x : doc->project().exemplars)
    if (const LoadedFrame* g = session_.features().frame(x.frame); g && g->features && x.frame != frame)
      others.push_back(project::renderedFrame(*g->features, background));
  std::vector<const learn::RenderedFrame*> all = {&rendered};
  for (const auto& o : others) all.push_back(&o);
  learn::RenderExemplarSettings settings;
  settings.exposure = learn::renderExposure(all);
  learn::ExemplarAnnotation made =
      learn::exemplarFromRender(channels, f->features->width, f->features->height, frame, settings, &rendered);
  if (made.width != e->width || made.height != e->height)
    throw InputError(fmt::format("the features of frame {} are {}x{} but the exemplar is {}x{}", frame, made.width,
                                 made.height, e->width, e->height));
  std::vector<std::unique_ptr<Command>> steps;
  const std::string what = "start from the render";
  for (LayerKind k : {LayerKind::Color, LayerKind::Mask})
    if (!layerImage(made, k).empty())
      steps.push_back(replaceLayerCommand(doc->project(), frame, k, layerImage(made, k), what));
  steps.push_back(std::make_unique<StrokeListEdit>(frame, e->strokes, made.strokes, what));
  const std::size_t strokes = made.strokes.size();
  doc->execute(std::make_unique<CommandGroup>(std::move(steps), what));
  editor_.selection.clear();
  state_.status =
      fmt::format("frame {}: colour layer, mask and {} strokes made from the render (Ctrl+Z undoes)", frame, strokes);
}

void Editor::reloadChangedLayers() {
  Document* doc = session_.document();
  const auto now = std::chrono::steady_clock::now();
  if (!doc || now - lastWatch_ < std::chrono::milliseconds(250) || editor_.tools.currentTool().active()) return;
  lastWatch_ = now;
  for (const LayerLink& l : watcher_.poll(now)) {
    if (!doc->project().exemplar(l.frame)) {
      watcher_.unlink(l.frame);
      continue;
    }
    try {
      doc->execute(importLayerCommand(doc->project(), l.frame, l.kind, l.file));
      state_.status = fmt::format("reloaded the {} layer of frame {}: {} changed on disk (Ctrl+Z undoes)",
                                  layerName(l.kind), l.frame, l.file.string());
      log::info("{}", state_.status);
    } catch (const Error& e) {  // a bad picture: say so, keep the layer, retry on the next change
      state_.status = fmt::format("could not reload the {} layer of frame {}: {}", layerName(l.kind), l.frame,
                                  displayText(e.what()));
      log::warn("{}", state_.status);
    }
  }
}

}  // namespace plume::ui
