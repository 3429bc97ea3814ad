#include "ui/replay.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <sys/resource.h>

#include <fmt/format.h>

#include "ui/canvas.h"
#include "ui/style_panels.h"
#include "util/error.h"
#include "util/log.h"

namespace plume::ui {
namespace {

using json::Json;

const std::vector<std::string> kOps = {"open",  "wait_idle", "tool",   "brush",        "view",   "frame",
                                       "drag",  "click",     "key",    "save",         "save_as", "add_exemplar",
                                       "frames", "screenshot", "quit", "fit",          "remove_exemplar", "layer", "basis", "idle", "close_window", "preview", "set", "export", "scrub", "wait_sequence", "snapshot", "recovery", "import_layer", "export_layer", "erase", "label", "swatch", "selection_width", "from_render", "copy_file"};

glm::vec2 point(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    throw InputError(fmt::format("{} must be [x, y]", where));
  const double x = j[0].get<double>(), y = j[1].get<double>();
  if (std::abs(x) > 1e9 || std::abs(y) > 1e9) throw InputError(fmt::format("{} is out of range", where));
  return {float(x), float(y)};
}

/// An integer field (absent: `fallback`). A number outside int's range, or with a fraction, is an
/// error naming it — nlohmann's own conversion of 1e70 to int is undefined behaviour (found by
/// fuzz_replay, issue 18).
int intField(const Json& j, const char* key, int fallback, const std::string& where) {
  if (!j.contains(key)) return fallback;
  const Json& v = j[key];
  if (!v.is_number()) throw InputError(fmt::format("{}.{} must be a whole number", where, key));
  const double d = v.get<double>();
  if (!(d >= double(std::numeric_limits<int>::min()) && d <= double(std::numeric_limits<int>::max())) ||
      d != std::floor(d))
    throw InputError(fmt::format("{}.{} must be a whole number between {} and {}", where, key,
                                 std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  return int(d);
}

/// A number field (absent: `fallback`).
double numberField(const Json& j, const char* key, double fallback, const std::string& where) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_number()) throw InputError(fmt::format("{}.{} must be a number", where, key));
  return j[key].get<double>();
}

/// The key index (GLFW key code, as ImGui's GLFW backend uses) of a key name.
int keyCode(const std::string& name, const ImGuiIO& io) {
  if (name.size() == 1) return std::toupper(static_cast<unsigned char>(name[0]));
  if (name == "f1") return 290;  // GLFW_KEY_F1: the backend indexes io.KeysDown by GLFW key codes
  static const std::vector<std::pair<std::string, ImGuiKey>> named = {
      {"delete", ImGuiKey_Delete},     {"backspace", ImGuiKey_Backspace}, {"escape", ImGuiKey_Escape},
      {"enter", ImGuiKey_Enter},       {"space", ImGuiKey_Space},         {"left", ImGuiKey_LeftArrow},
      {"right", ImGuiKey_RightArrow},  {"up", ImGuiKey_UpArrow},          {"down", ImGuiKey_DownArrow},
      {"tab", ImGuiKey_Tab}};
  for (const auto& [n, k] : named)
    if (n == name) return io.KeyMap[k];
  throw InputError(fmt::format("unknown key '{}'", name));
}

/// CPU time of the whole process (every thread, the GL driver's included), seconds.
double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

std::vector<ReplayStep> readReplay(const std::filesystem::path& file) {
  Json doc = json::parseFile(file, json::kReplayFile);
  if (doc.is_object() && doc.contains("steps")) doc = doc["steps"];
  if (!doc.is_array()) throw InputError("a replay is a JSON array of steps", {.file = file.string()});
  std::vector<ReplayStep> steps;
  for (std::size_t i = 0; i < doc.size(); ++i) {
    const Json& j = doc[i];
    const std::string where = fmt::format("step {}", i);
    try {
      if (!j.is_object() || !j.contains("do") || !j["do"].is_string())
        throw InputError(where + " needs \"do\": the operation");
      ReplayStep s;
      s.line = int(i);
      s.op = j["do"].get<std::string>();
      if (std::find(kOps.begin(), kOps.end(), s.op) == kOps.end())
        throw InputError(fmt::format("{}: unknown operation '{}'", where, s.op));
      for (const char* key : {"path", "name", "key", "action"})
        if (j.contains(key)) s.text = j[key].get<std::string>();
      if (j.contains("from")) s.from = point(j["from"], where + ".from");
      if (j.contains("to")) s.to = point(j["to"], where + ".to");
      if (j.contains("at")) s.from = s.to = point(j["at"], where + ".at");
      s.screen = j.value("space", std::string("image")) == "screen";
      s.shift = j.value("shift", false);
      s.alt = j.value("alt", false);
      s.button = intField(j, "button", 0, where);
      const int count = s.op == "frames" ? 1 : s.op == "wait_sequence" ? 0 : 12;
      s.count = intField(j, "steps", intField(j, "count", intField(j, "frame", count, where), where), where);
      for (const char* key : {"first", "last", "canvas", "index"}) (void)intField(j, key, 0, where);  // read later
      s.timeout = numberField(j, "timeout", 300.0, where);
      s.seconds = numberField(j, "seconds", 10.0, where);
      if (s.op == "brush" || s.op == "layer" || s.op == "set" || s.op == "export" || s.op == "import_layer" ||
          s.op == "export_layer" || s.op == "label" || s.op == "swatch" || s.op == "selection_width" ||
          s.op == "from_render" || s.op == "copy_file")
        s.brush = j;
      if (s.op == "set" && (!j.contains("key") || !j.contains("value") || s.text.find('.') == std::string::npos))
        throw InputError(where + " needs \"key\": GROUP.KEY and \"value\"");
      if (s.op == "scrub") {
        if (!j.contains("first") || !j.contains("last")) throw InputError(where + " needs \"first\" and \"last\"");
        s.from = {float(intField(j, "first", 0, where)), 0.0f};
        s.to = {float(intField(j, "last", 0, where)), 0.0f};
      }
      if (s.button != 0 && s.button != 2) throw InputError(where + ".button must be 0 (left) or 2 (middle)");
      if ((s.op == "open" || s.op == "screenshot" || s.op == "save_as") && s.text.empty())
        throw InputError(where + " needs \"path\"");
      steps.push_back(std::move(s));
    } catch (const InputError& e) {
      throw InputError(e.what(), {.file = file.string()});
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: {}", where, e.what()), {.file = file.string()});
    }
  }
  return steps;
}

Json timingSummary(std::vector<double> s) {
  if (s.empty()) return Json::object();
  std::sort(s.begin(), s.end());
  auto q = [&](double p) { return 1000.0 * s[std::min(s.size() - 1, std::size_t(p * double(s.size() - 1) + 0.5))]; };
  double sum = 0.0;
  for (double v : s) sum += v;
  return {{"frames", s.size()},     {"mean_ms", 1000.0 * sum / double(s.size())},
          {"p50_ms", q(0.5)},       {"p90_ms", q(0.9)},
          {"p99_ms", q(0.99)},      {"max_ms", 1000.0 * s.back()}};
}

glm::vec2 Replay::toScreen(ReplayHost& host, const ReplayStep& s, glm::vec2 p) const {
  return s.screen ? p : imageToScreen(host.editor().canvas, p);
}

void Replay::applyInput(ImGuiIO& io) const {
  io.MousePos = ImVec2(mouse_.x, mouse_.y);
  for (int b = 0; b < 3; ++b) io.MouseDown[b] = buttons_[b];
  io.KeyShift = shift_;
  io.KeyAlt = alt_;
  io.KeyCtrl = ctrl_;
  for (int k = 0; k < 512; ++k) io.KeysDown[k] = false;
  for (int k : keysDown_) io.KeysDown[k] = true;
}

bool Replay::stepMouse(ReplayHost& host, const ReplayStep& s) {
  const int moves = std::max(1, s.count);
  const bool click = s.op == "click";
  // Phases: 0 hover at `from`; 1 press; 2 … moves + 1 move towards `to`; then release; then rest.
  if (phase_ == 0) {
    mouse_ = toScreen(host, s, s.from);
    shift_ = s.shift;
    alt_ = s.alt;
  } else if (phase_ == 1) {
    buttons_[s.button] = true;
  } else if (!click && phase_ <= moves + 1) {
    const float t = float(phase_ - 1) / float(moves);
    mouse_ = toScreen(host, s, s.from + (s.to - s.from) * t);
  } else if (phase_ == (click ? 2 : moves + 2)) {
    buttons_[s.button] = false;
  } else {
    shift_ = alt_ = false;
    return true;
  }
  ++phase_;
  return false;
}

bool Replay::stepKey(const ReplayStep& s, ImGuiIO& io) {
  if (phase_ == 0) {
    std::string name = s.text;
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    ctrl_ = shift_ = alt_ = false;
    for (std::size_t plus; (plus = name.find('+')) != std::string::npos && plus + 1 < name.size();) {
      const std::string mod = name.substr(0, plus);
      if (mod == "ctrl") ctrl_ = true;
      else if (mod == "shift") shift_ = true;
      else if (mod == "alt") alt_ = true;
      else throw InputError(fmt::format("replay step {}: unknown modifier '{}'", s.line, mod));
      name = name.substr(plus + 1);
    }
    keysDown_ = {keyCode(name, io)};
    ++phase_;
    return false;
  }
  keysDown_.clear();
  ctrl_ = shift_ = alt_ = false;
  return true;
}

bool Replay::stepCommand(ReplayHost& host, const ReplayStep& s) {
  EditorState& ed = host.editor();
  if (s.op == "open") {
    host.dispatch({.kind = ActionKind::Open, .path = s.text, .confirmed = true});
  } else if (s.op == "wait_idle") {
    if (phase_ == 0) waitStart_ = std::chrono::steady_clock::now();
    ++phase_;
    // Two quiet frames: a job that just ended has its result on screen.
    if (!host.idle()) {
      phase_ = 1;
      if (std::chrono::steady_clock::now() - waitStart_ > std::chrono::duration<double>(s.timeout))
        throw InputError(fmt::format("replay step {}: the jobs were not idle within {} s", s.line, s.timeout));
      return false;
    }
    return phase_ > 3;
  } else if (s.op == "tool") {
    auto it = std::find_if(std::begin(kAllTools), std::end(kAllTools), [&](ToolKind k) { return s.text == toolId(k); });
    if (it == std::end(kAllTools)) throw InputError(fmt::format("replay step {}: unknown tool '{}'", s.line, s.text));
    ed.tools.choose(*it);
  } else if (s.op == "erase") {
    const EraseTarget all[] = {EraseTarget::Color, EraseTarget::Mask, EraseTarget::Regions, EraseTarget::Strokes};
    auto it = std::find_if(std::begin(all), std::end(all), [&](EraseTarget t) { return s.text == eraseTargetName(t); });
    if (it == std::end(all))
      throw InputError(fmt::format("replay step {}: erase is colour, mask, regions or strokes", s.line));
    ed.tools.eraseTarget = *it;
  } else if (s.op == "label" || s.op == "swatch") {
    paletteStep(host, s);
  } else if (s.op == "copy_file") {
    // For tests: stands in for another program (Krita, Photoshop) saving over a file.
    std::error_code ec;
    std::filesystem::copy_file(s.brush.value("source", std::string()), s.text,
                               std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) throw InputError(fmt::format("replay step {}: cannot copy to {}: {}", s.line, s.text, ec.message()));
  } else if (s.op == "selection_width") {
    host.dispatch({.kind = ActionKind::SetSelectionWidth, .value = s.brush.value("width", 0.0)});
  } else if (s.op == "from_render") {
    host.dispatch({.kind = ActionKind::StartFromRender,
                   .frame = host.state().frame,
                   .confirmed = s.brush.value("confirmed", false)});
  } else if (s.op == "brush") {
    ed.brush.size = s.brush.value("size", ed.brush.size);
    ed.brush.hardness = s.brush.value("hardness", ed.brush.hardness);
    ed.brush.opacity = s.brush.value("opacity", ed.brush.opacity);
    if (s.brush.contains("color")) {
      const auto c = s.brush["color"].get<std::vector<float>>();
      if (c.size() != 3) throw InputError(fmt::format("replay step {}: color must be [r, g, b]", s.line));
      ed.brush.color = {c[0], c[1], c[2]};
    }
  } else if (s.op == "layer") {
    LayerDisplay* layer = s.text == "colour"         ? &ed.colorLayer
                          : s.text == "mask"         ? &ed.maskLayer
                          : s.text == "regions"      ? &ed.regionLayer
                          : s.text == "strokes"      ? &ed.strokeLayer
                          : s.text == "feature view" ? &ed.featureLayer
                                                     : nullptr;
    if (!layer) throw InputError(fmt::format("replay step {}: unknown layer '{}'", s.line, s.text));
    layer->visible = s.brush.value("visible", layer->visible);
    layer->opacity = s.brush.value("opacity", layer->opacity);
  } else if (s.op == "set") {
    // A render setting, as the Style window sets it (validated, one undoable edit).
    const std::size_t dot = s.text.find('.');
    const json::Json style =
        styleWith(host.projectStyle(), s.text.substr(0, dot), s.text.substr(dot + 1), s.brush["value"]);
    if (const std::string why = styleProblem(style, 24.0); !why.empty())
      throw InputError(fmt::format("replay step {}: {}", s.line, why));
    host.dispatch({.kind = ActionKind::SetStyle, .path = "set " + s.text, .value = style});
  } else if (s.op == "export") {
    ExportSettings& x = ed.exportSettings;
    x.first = s.brush.value("first", x.first);
    x.last = s.brush.value("last", x.last);
    x.canvasWidth = s.brush.value("canvas", x.canvasWidth);
    x.exr = s.brush.value("exr", x.exr);
    x.gif = s.brush.value("gif", x.gif);
    x.mp4 = s.brush.value("mp4", false);
    if (!s.text.empty()) x.out = s.text;
    ed.exportSettingsFor = true;
    host.dispatch({ActionKind::Export});
  } else if (s.op == "preview") {
    if (s.text == "off") ed.preview = PreviewMode::Off;
    else if (s.text == "painted") ed.preview = PreviewMode::Painted;
    else if (s.text == "side_by_side") ed.preview = PreviewMode::SideBySide;
    else if (s.text == "compare") ed.preview = PreviewMode::Compare;
    else throw InputError(fmt::format("replay step {}: preview is off, painted, side_by_side or compare", s.line));
  } else if (s.op == "import_layer" || s.op == "export_layer") {
    host.dispatch({.kind = s.op == "import_layer" ? ActionKind::ImportLayer : ActionKind::ExportLayer,
                   .path = s.text,
                   .frame = host.state().frame,
                   .value = s.brush.value("layer", std::string("colour"))});
  } else if (s.op == "recovery") {
    if (s.text == "restore") host.dispatch({ActionKind::RestoreRecovery});
    else if (s.text == "discard") host.dispatch({ActionKind::DiscardRecovery});
    else throw InputError(fmt::format("replay step {}: recovery is restore or discard", s.line));
  } else if (s.op == "snapshot") {
    if (s.text == "keep") host.dispatch({ActionKind::KeepSnapshot});
    else if (s.text == "drop") host.dispatch({ActionKind::DropSnapshot});
    else throw InputError(fmt::format("replay step {}: snapshot is keep or drop", s.line));
  } else if (s.op == "basis") {
    ed.basisDisplay = s.text == "arrows" ? BasisDisplay::Arrows : BasisDisplay::Lic;
  } else if (s.op == "view") {
    ed.view = s.text;
    pendingView_ = s.text;
    pendingViewFrames_ = 0;
  } else if (s.op == "frame") {
    host.state().frame = s.count;
    host.state().playing = false;
  } else if (s.op == "fit") {
    ed.canvas.fitRequested = true;
  } else if (s.op == "save") {
    host.dispatch({ActionKind::Save});
  } else if (s.op == "save_as") {
    host.dispatch({ActionKind::SaveAs, s.text});
  } else if (s.op == "add_exemplar" || s.op == "remove_exemplar") {
    host.dispatch({.kind = s.op == "add_exemplar" ? ActionKind::AddExemplar : ActionKind::RemoveExemplar,
                   .frame = s.count});
  } else if (s.op == "idle") {
    if (!idleStart_) {
      idleStart_ = std::chrono::steady_clock::now();
      idleCpuStart_ = processCpuSeconds();
      idleFrames_ = 0;
      return false;
    }
    ++idleFrames_;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - *idleStart_).count();
    if (wall < s.seconds) return false;
    const double cpu = processCpuSeconds() - idleCpuStart_;
    idle_.push_back({{"seconds", wall}, {"cpu_seconds", cpu}, {"cpu_fraction_of_a_core", cpu / wall},
                     {"frames_drawn", idleFrames_}});
    idleStart_.reset();
  } else if (s.op == "wait_sequence") {
    if (phase_ == 0) waitStart_ = std::chrono::steady_clock::now();
    phase_ = 1;
    if (host.sequenceDone(s.count)) return true;
    if (std::chrono::steady_clock::now() - waitStart_ > std::chrono::duration<double>(s.timeout))
      throw InputError(fmt::format("replay step {}: the painted timeline was not done within {} s", s.line, s.timeout));
    return false;
  } else if (s.op == "scrub") {
    // One frame further per drawn frame, from `first` to `last`, as a drag on the timeline does.
    const int a = int(s.from.x), b = int(s.to.x);
    const int f = a + (b >= a ? phase_ : -phase_);
    host.state().frame = f;
    host.state().playing = false;
    scrubFrame_ = true;
    ++phase_;
    return f == b;
  } else if (s.op == "frames") {
    return ++phase_ >= s.count;
  } else if (s.op == "screenshot") {
    host.screenshot(s.text);
  } else if (s.op == "close_window") {
    host.dispatch({ActionKind::Quit});  // as the window's close button: asks when there are unsaved changes
  } else if (s.op == "quit") {
    host.dispatch({.kind = ActionKind::Quit, .confirmed = true});
    finished_ = true;
  }
  return true;
}

void Replay::paletteStep(ReplayHost& host, const ReplayStep& s) {
  EditorState& ed = host.editor();
  const std::string action = s.brush.value("action", std::string("add"));
  const int index = s.brush.value("index", 0);
  const Json color = s.brush.value("color", Json());
  if (s.op == "swatch") {
    if (action == "add") host.dispatch({.kind = ActionKind::AddSwatch, .value = color.is_null() ? Json::array({ed.brush.color.r, ed.brush.color.g, ed.brush.color.b}) : color});
    else if (action == "remove") host.dispatch({.kind = ActionKind::RemoveSwatch, .frame = index});
    else throw InputError(fmt::format("replay step {}: swatch action is add or remove", s.line));
    return;
  }
  if (action == "add") {
    Json v = Json::object();
    if (s.brush.contains("name")) v["name"] = s.brush["name"];
    if (!color.is_null()) v["color"] = color;
    host.dispatch({.kind = ActionKind::AddLabel, .value = v});
  } else if (action == "select") {
    ed.currentLabel = index;
  } else if (action == "rename") {
    host.dispatch({.kind = ActionKind::RenameLabel, .path = s.brush.value("name", std::string()), .frame = index});
  } else if (action == "recolor") {
    host.dispatch({.kind = ActionKind::RecolorLabel, .frame = index, .value = color});
  } else if (action == "remove") {
    host.dispatch({.kind = ActionKind::RemoveLabel, .frame = index});
  } else {
    throw InputError(fmt::format("replay step {}: label action is add, select, rename, recolor or remove", s.line));
  }
}

bool Replay::beforeFrame(ReplayHost& host, ImGuiIO& io) {
  if (pendingView_) {
    if (host.viewShown(*pendingView_)) {
      viewSwitchFrames_.push_back(pendingViewFrames_);
      pendingView_.reset();
    } else {
      ++pendingViewFrames_;
    }
  }
  inputFrame_ = false;
  scrubFrame_ = false;
  // Steps that take no frame of their own run back to back.
  for (int guard = 0; guard < 64 && !finished_ && next_ < steps_.size(); ++guard) {
    const ReplayStep& s = steps_[next_];
    bool done;
    inputFrame_ = inputFrame_ || s.op == "drag" || s.op == "click" || s.op == "key";
    if (s.op == "drag" || s.op == "click")
      done = stepMouse(host, s);
    else if (s.op == "key")
      done = stepKey(s, io);
    else
      done = stepCommand(host, s);
    if (!done) break;
    ++next_;
    phase_ = 0;
    // These end the frame's steps: their effect must be drawn (or captured) before what follows.
    if (s.op == "drag" || s.op == "click" || s.op == "key" || s.op == "open" || s.op == "save" ||
        s.op == "screenshot" || s.op == "scrub")
      break;
  }
  if (next_ >= steps_.size()) finished_ = true;
  applyInput(io);
  return !finished_;
}

void Replay::afterFrame(double uiSeconds) {
  uiSeconds_.push_back(uiSeconds);
  if (inputFrame_) inputSeconds_.push_back(uiSeconds);
  if (scrubFrame_) scrubSeconds_.push_back(uiSeconds);
}

Json Replay::report(const ReplayHost& host) const {
  Json j = {{"ui_thread", timingSummary(uiSeconds_)},
            {"ui_thread_during_edits", timingSummary(inputSeconds_)},
            {"ui_thread_during_scrub", timingSummary(scrubSeconds_)},
            {"view_switch_frames", viewSwitchFrames_},
            {"app", host.timings()},  {"idle", idle_}, {"steps", steps_.size()}, {"steps_done", next_}};
  return j;
}

}  // namespace plume::ui
