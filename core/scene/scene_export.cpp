#include "scene/scene_export.h"

#include "scene/scene_file.h"
#include "scene/vdb_source.h"
#include "util/fs.h"

namespace plume::scene {
namespace {

using json::Json;

Json vec(const glm::dvec3& v) {
  return Json::array({v.x, v.y, v.z});
}

Json rowMajor(const glm::dmat4& m) {
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m[0][r], m[1][r], m[2][r], m[3][r]});
  return rows;
}

const char* fitName(SensorFit f) {
  return f == SensorFit::Horizontal ? "horizontal" : f == SensorFit::Vertical ? "vertical" : "auto";
}

Json lightJson(const Light& l) {
  Json j = {{"name", l.name}, {"color", vec(l.color)}, {"intensity", l.intensity}};
  switch (l.type) {
    case LightType::Point:
      j["type"] = "point";
      j["position"] = vec(l.position);
      j["inverse_square"] = l.inverseSquare;
      break;
    case LightType::Directional:
      j["type"] = "directional";
      j["direction"] = vec(l.direction);
      break;
    case LightType::Ambient: j["type"] = "ambient"; break;
  }
  return j;
}

}  // namespace

Json sceneDocument(const Scene& scene, int first, int last) {
  Json doc;
  doc["plume_scene"] = kSceneFileVersion;
  doc["name"] = scene.name;
  doc["frames"] = {{"start", first}, {"end", last}, {"fps", scene.fps}};
  Camera c0 = scene.camera.at(first);
  Json cam = {{"width", c0.width}, {"height", c0.height}};
  Json frames = Json::array();
  for (int f = first; f <= last; ++f) {
    Camera c = scene.camera.at(f);
    frames.push_back({{"frame", f},
                      {"matrix_world", rowMajor(c.cameraToWorld)},
                      {"fov_deg", c.fovDeg},
                      {"sensor_fit", fitName(c.fit)},
                      {"shift", {c.shift.x, c.shift.y}},
                      {"clip", {c.clipNear, c.clipFar}}});
  }
  cam["frames"] = frames;
  doc["camera"] = cam;
  Json lights = Json::array();
  for (const LightTrack& t : scene.lights) {
    if (!t.animated()) {
      lights.push_back(lightJson(t.first()));
      continue;
    }
    Json j = lightJson(t.at(first));
    Json keys = Json::array();
    for (int f = first; f <= last; ++f) {
      Json k = lightJson(t.at(f));
      k.erase("name");
      k.erase("type");
      k["frame"] = f;
      keys.push_back(k);
    }
    j["keyframes"] = keys;
    lights.push_back(j);
  }
  doc["lights"] = lights;
  const Medium& m = scene.medium;
  Json medium = {{"albedo", vec(m.albedo)},
                 {"phase", {{"g1", m.g1}, {"g2", m.g2}, {"blend", m.gBlend}}},
                 {"extinction_scale", scene.extinctionScale}};
  if (m.emission != Medium::Emission::None)
    medium["emission"] = {{"model", m.emission == Medium::Emission::Planck ? "planck" : "cycles_blackbody"},
                          {"scale", m.emissionScale},
                          {"channel", m.emissionChannel},
                          {"temperature_scale", m.blackbodyScale},
                          {"temperature_offset", m.blackbodyOffset},
                          {"threshold", m.emissionThreshold}};
  doc["medium"] = medium;
  doc["background"] = vec(scene.background);
  return doc;
}

Json exportScene(const Scene& scene, const std::filesystem::path& dir, const ExportOptions& options,
                 const RunContext& ctx) {
  int first = options.frameStart ? options.frameStart : scene.frameStart;
  int last = options.frameEnd ? options.frameEnd : scene.frameEnd;
  if (first < scene.frameStart || last > scene.frameEnd || last < first)
    throw InputError(fmt::format("export frames {}–{} are outside the scene's range {}–{}", first, last,
                                 scene.frameStart, scene.frameEnd),
                     {.file = scene.origin});
  std::filesystem::create_directories(dir);
  Json doc = sceneDocument(scene, first, last);
  const std::string stem = scene.name.empty() ? "volume" : scene.name;
  if (scene.volume) {
    for (int f = first; f <= last; ++f) {
      ctx.cancel.check();
      ctx.report(double(f - first) / double(last - first + 1), "export volume");
      VolumeFrame frame = scene.volume->load(f, ctx);
      writeVdbFrame(dir / "vdb" / fmt::format("{}_{:04d}.vdb", stem, f), frame, options.halfPrecision);
    }
    doc["volume"] = {{"type", "vdb"}, {"files", fmt::format("vdb/{}_####.vdb", stem)}, {"velocity_layout", "centred"}};
  }
  Json surfaces = Json::array();
  for (const Surface& s : scene.surfaces) {
    Json sj = {{"name", s.name}, {"color", vec(s.color)}};
    if (s.source->animated()) {
      for (int f = first; f <= last; ++f)
        saveObj(dir / "surfaces" / fmt::format("{}_{:04d}.obj", s.name, f), s.source->mesh(f));
      sj["obj_sequence"] = fmt::format("surfaces/{}_####.obj", s.name);
    } else {
      saveObj(dir / "surfaces" / (s.name + ".obj"), s.source->mesh(first));
      sj["obj"] = fmt::format("surfaces/{}.obj", s.name);
    }
    surfaces.push_back(sj);
  }
  if (!surfaces.empty()) doc["surfaces"] = surfaces;
  fs::writeTextAtomically(dir / "scene.json", doc.dump(1));
  ctx.report(1.0, "export volume");
  return doc;
}

}  // namespace plume::scene
