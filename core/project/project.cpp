#include "project/project.h"

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>

#include "util/error.h"
#include "util/fs.h"
#include "util/hash.h"
#include "util/log.h"

namespace plume::project {
namespace {

using json::Json;

constexpr const char* kDataDir = "exemplars";

std::string hex(std::uint64_t h) {
  return fmt::format("{:016x}", h);
}

/// Whether `name` is one Plume's content-addressed scheme makes for an exemplar data file:
/// KIND_FRAME_HHHHHHHHHHHHHHHH.EXT (strokes .json; color, regions, mask .png).
bool isDataFileName(const std::string& name) {
  static const std::regex pattern(R"(^(strokes_-?\d+_[0-9a-f]{16}\.json|(color|regions|mask)_-?\d+_[0-9a-f]{16}\.png)$)");
  return std::regex_match(name, pattern);
}

/// Content-addressed name of an image: hash of its size, channels and pixels.
std::string imageName(const char* kind, int frame, const Image& img) {
  std::uint64_t h = hashValues({std::uint64_t(img.width), std::uint64_t(img.height), std::uint64_t(img.channels)});
  h = hashBytes(img.pixels.data(), img.pixels.size() * sizeof(float), h);
  return fmt::format("{}/{}_{:04d}_{}.png", kDataDir, kind, frame, hex(h));
}

Image readLayer(const std::filesystem::path& dir, const json::Reader& r, const learn::ExemplarAnnotation& e,
                const char* what) {
  const std::filesystem::path file = dir / r.string();
  if (!std::filesystem::exists(file)) r.fail(fmt::format("{} layer file '{}' does not exist", what, file.string()));
  Image img = readImage(file);
  if (img.width != e.width || img.height != e.height)
    throw InputError(fmt::format("{} layer is {}×{} but exemplar {} is {}×{}", what, img.width, img.height, e.frame,
                                 e.width, e.height),
                     {.file = file.string(), .frame = e.frame});
  return img;
}

}  // namespace

learn::ExemplarAnnotation* Project::exemplar(int frame) {
  for (auto& e : exemplars)
    if (e.frame == frame) return &e;
  return nullptr;
}

const learn::ExemplarAnnotation* Project::exemplar(int frame) const {
  return const_cast<Project*>(this)->exemplar(frame);
}

std::filesystem::path manifestPath(const std::filesystem::path& dir) {
  return dir / "project.json";
}

std::string strokesText(const std::vector<learn::StrokeAnnotation>& strokes) {
  Json arr = Json::array();
  for (const auto& s : strokes) {
    Json pts = Json::array();
    for (const glm::dvec2& p : s.points) pts.push_back({p.x, p.y});
    arr.push_back({{"points", pts}, {"width", s.width}});
  }
  return Json({{"plume_strokes", 1}, {"strokes", arr}}).dump(1);
}

std::vector<learn::StrokeAnnotation> readStrokes(const std::filesystem::path& file) {
  const Json doc = json::parseFile(file, json::kAnnotationFile);
  const json::Reader r(doc, file.string());
  if (r.at("plume_strokes").integer() != 1) r.at("plume_strokes").fail("unsupported strokes version (1 expected)");
  const json::Reader arr = r.at("strokes");
  std::vector<learn::StrokeAnnotation> out;
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const json::Reader s = arr[i];
    learn::StrokeAnnotation a;
    const json::Reader pts = s.at("points");
    for (std::size_t k = 0; k < pts.size(); ++k) a.points.push_back(pts[k].vec2());
    a.width = s.at("width").number();
    if (!(a.width > 0.0)) s.at("width").fail("width must be > 0");
    s.finish();
    out.push_back(std::move(a));
  }
  r.finish();
  return out;
}

namespace {

/// An sRGB colour [r, g, b] with every component in [0, 1].
glm::vec3 unitColor(const json::Reader& r) {
  const glm::dvec3 c = r.vec3();
  for (int i = 0; i < 3; ++i)
    if (!(c[i] >= 0.0 && c[i] <= 1.0)) r.fail(fmt::format("colour component {} is outside [0, 1]", c[i]));
  return glm::vec3(c);
}

std::vector<RegionLabel> readLabels(const json::Reader& r) {
  std::vector<RegionLabel> labels;
  std::set<LabelColor> colors;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const json::Reader l = r[i];
    RegionLabel label{.name = l.at("name").string(), .color = unitColor(l.at("color"))};
    if (!colors.insert(labelColor(label.color)).second)
      l.at("color").fail("two labels have the same colour (a region layer could not tell them apart)");
    l.finish();
    labels.push_back(std::move(label));
  }
  return labels;
}

}  // namespace

LabelColor labelColor(glm::vec3 c) {
  auto q = [](float v) { return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  return {q(c.r), q(c.g), q(c.b)};
}

std::map<LabelColor, int> regionLabelIds(const Project& p) {
  std::map<LabelColor, int> ids;
  for (std::size_t i = 0; i < p.labels.size(); ++i) ids.emplace(labelColor(p.labels[i].color), int(i) + 1);
  std::set<LabelColor> others;
  for (const learn::ExemplarAnnotation& e : p.exemplars) {
    const Image& g = e.regions;
    if (g.empty() || g.channels < 3) continue;
    for (std::size_t i = 0; i < std::size_t(g.width) * g.height; ++i) {
      const float* px = &g.pixels[i * std::size_t(g.channels)];
      if (g.channels >= 4 && px[3] < 0.5f) continue;
      const LabelColor c = labelColor({px[0], px[1], px[2]});
      if (!ids.count(c)) others.insert(c);
    }
  }
  int next = int(p.labels.size()) + 1;
  for (const LabelColor& c : others) ids.emplace(c, next++);
  return ids;
}

Project loadProject(const std::filesystem::path& dir) {
  const std::filesystem::path manifest = manifestPath(dir);
  if (!std::filesystem::exists(manifest))
    throw InputError("not a Plume project (no project.json)", {.file = manifest.string()});
  const Json doc = json::parseFile(manifest, json::kProjectFile);
  const json::Reader r(doc, manifest.string());
  // Version 1 is read as version 2 without the fluctuation groups of the style (nothing else
  // changed); saving writes version 2.
  const int version = r.at("plume_project").integer();
  if (version < 1 || version > kProjectVersion)
    r.at("plume_project")
        .fail(fmt::format("project version {} is not supported (this Plume reads 1 to {})", version, kProjectVersion));
  Project p;
  p.scene = r.at("scene").string();
  if (auto f = r.find("features")) {
    p.featureQuality = f->string("quality", p.featureQuality);
    if (auto set = f->find("set"))
      for (const std::string& k : set->keys()) {
        const json::Reader v = set->at(k);
        p.featureSettings[k] = v.isString() ? v.string() : v.raw().dump();
      }
    f->finish();
  }
  if (auto ex = r.find("exemplars"))
    for (std::size_t i = 0; i < ex->size(); ++i) {
      const json::Reader e = (*ex)[i];
      learn::ExemplarAnnotation a;
      a.frame = e.at("frame").integer();
      const glm::dvec2 size = e.at("size").vec2();
      if (!(size.x >= 1.0 && size.y >= 1.0 && size.x <= kMaxImageSide && size.y <= kMaxImageSide) ||
          size != glm::floor(size))
        e.at("size").fail(fmt::format("exemplar size {}×{} is not a whole number of pixels in 1–{}", size.x, size.y,
                                      kMaxImageSide));
      a.width = int(size.x);
      a.height = int(size.y);
      if (p.exemplar(a.frame)) e.at("frame").fail(fmt::format("frame {} is listed twice", a.frame));
      if (auto s = e.find("strokes")) {
        const std::filesystem::path file = dir / s->string();
        if (!std::filesystem::exists(file)) s->fail(fmt::format("strokes file '{}' does not exist", file.string()));
        a.strokes = readStrokes(file);
      }
      if (auto c = e.find("color")) a.color = readLayer(dir, *c, a, "colour");
      if (auto g = e.find("regions")) a.regions = readLayer(dir, *g, a, "region");
      if (auto m = e.find("mask")) a.mask = readLayer(dir, *m, a, "mask");
      if (auto m = e.find("made_from")) a.madeFrom = m->string();
      e.finish();
      p.exemplars.push_back(std::move(a));
    }
  std::sort(p.exemplars.begin(), p.exemplars.end(), [](const auto& a, const auto& b) { return a.frame < b.frame; });
  if (auto v = r.find("validation_frame")) p.validationFrame = v->integer();
  if (auto s = r.find("selection")) p.selection = s->raw();
  if (auto s = r.find("style")) p.style = s->raw();
  if (auto l = r.find("labels")) p.labels = readLabels(*l);
  if (auto s = r.find("swatches"))
    for (std::size_t i = 0; i < s->size(); ++i) p.swatches.push_back(unitColor((*s)[i]));
  r.finish();
  return p;
}

std::function<void(std::string_view)> cancelBeforeManifest(const CancelToken& cancel) {
  return [cancel](std::string_view point) {
    if (point != "manifest-written") cancel.check();
  };
}

void saveProject(const std::filesystem::path& dir, const Project& p,
                 const std::function<void(std::string_view)>& faultPoint) {
  fs::createFolder(dir / kDataDir);
  std::set<std::string> referenced;
  Json exemplars = Json::array();
  std::vector<const learn::ExemplarAnnotation*> sorted;
  for (const auto& e : p.exemplars) sorted.push_back(&e);
  std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->frame < b->frame; });
  for (const learn::ExemplarAnnotation* e : sorted) {
    if (e->width < 1 || e->height < 1)
      throw InputError(fmt::format("exemplar {} has no size", e->frame), {.frame = e->frame});
    Json j = {{"frame", e->frame}, {"size", {e->width, e->height}}};
    // New data files first; an existing file of the same name has the same content.
    const std::string text = strokesText(e->strokes);
    const std::string strokes =
        fmt::format("{}/strokes_{:04d}_{}.json", kDataDir, e->frame, hex(hashBytes(text.data(), text.size())));
    if (!std::filesystem::exists(dir / strokes)) fs::writeTextAtomically(dir / strokes, text);
    j["strokes"] = strokes;
    referenced.insert(strokes);
    auto layer = [&](const char* key, const char* kind, const Image& img) {
      if (img.empty()) return;
      if (img.width != e->width || img.height != e->height)
        throw InputError(fmt::format("{} layer of exemplar {} is {}×{}, the exemplar {}×{}", kind, e->frame, img.width,
                                     img.height, e->width, e->height),
                         {.frame = e->frame});
      const std::string name = imageName(kind, e->frame, img);
      if (!std::filesystem::exists(dir / name)) writeImage(dir / name, img);
      j[key] = name;
      referenced.insert(name);
    };
    layer("color", "color", e->color);
    layer("regions", "regions", e->regions);
    layer("mask", "mask", e->mask);
    if (!e->madeFrom.empty()) j["made_from"] = e->madeFrom;
    exemplars.push_back(std::move(j));
    if (faultPoint) faultPoint("exemplar-written");
  }
  Json features = {{"quality", p.featureQuality}, {"set", Json::object()}};
  for (const auto& [k, v] : p.featureSettings) features["set"][k] = v;
  Json manifest = {
      {"plume_project", kProjectVersion}, {"scene", p.scene}, {"features", features}, {"exemplars", exemplars}};
  if (p.validationFrame) manifest["validation_frame"] = *p.validationFrame;
  if (!p.selection.is_null()) manifest["selection"] = p.selection;
  if (!p.style.is_null()) manifest["style"] = p.style;
  if (!p.labels.empty()) {
    Json labels = Json::array();
    for (const RegionLabel& l : p.labels) labels.push_back({{"name", l.name}, {"color", {l.color.r, l.color.g, l.color.b}}});
    manifest["labels"] = std::move(labels);
  }
  if (!p.swatches.empty()) {
    Json swatches = Json::array();
    for (const glm::vec3& c : p.swatches) swatches.push_back({c.r, c.g, c.b});
    manifest["swatches"] = std::move(swatches);
  }
  if (faultPoint) faultPoint("data-written");
  // The commit point.
  fs::writeTextAtomically(manifestPath(dir), manifest.dump(1));
  if (faultPoint) faultPoint("manifest-written");
  // Data files no manifest names any more — only names Plume's content-addressed scheme makes;
  // anything else in the folder (an artist's backup, notes) is left alone.
  fs::removeStaleTemporaries(dir);
  fs::removeStaleTemporaries(dir / kDataDir);
  for (const auto& entry : std::filesystem::directory_iterator(dir / kDataDir)) {
    const std::string rel = std::string(kDataDir) + "/" + entry.path().filename().string();
    if (entry.is_regular_file() && !referenced.count(rel) && isDataFileName(entry.path().filename().string())) {
      std::error_code ec;
      std::filesystem::remove(entry.path(), ec);
      if (ec) log::warn("could not remove the unused project file {}: {}", entry.path().string(), ec.message());
    }
  }
}

std::string resolvedScene(const std::filesystem::path& dir, const Project& p) {
  if (p.scene.rfind("builtin:", 0) == 0) return p.scene;
  const std::filesystem::path path(p.scene);
  return path.is_absolute() ? p.scene : (dir / path).lexically_normal().string();
}

}  // namespace plume::project
