#include "scene/scene_info.h"

#include <sstream>

namespace plume::scene {
namespace {

using json::Json;

Json vec(const glm::dvec3& v) {
  return Json::array({v.x, v.y, v.z});
}
Json ivec(const glm::ivec3& v) {
  return Json::array({v.x, v.y, v.z});
}

const char* fitName(SensorFit f) {
  switch (f) {
    case SensorFit::Horizontal: return "horizontal";
    case SensorFit::Vertical: return "vertical";
    default: return "auto";
  }
}

const char* lightTypeName(LightType t) {
  switch (t) {
    case LightType::Directional: return "directional";
    case LightType::Ambient: return "ambient";
    default: return "point";
  }
}

const char* emissionName(Medium::Emission e) {
  switch (e) {
    case Medium::Emission::Planck: return "planck";
    case Medium::Emission::CyclesBlackbody: return "cycles_blackbody";
    default: return "none";
  }
}

Json gridJson(const GridInfo& g) {
  Json j = {{"name", g.name},
            {"channel", g.channel},
            {"type", g.type},
            {"class", g.gridClass},
            {"storage", g.storage},
            {"active_voxels", g.activeVoxels},
            {"non_finite", g.nonFinite},
            {"outlier_voxels", g.outlierVoxels},
            {"outlier_groups", g.outlierGroups},
            {"voxel_size", vec(g.voxelSize)},
            {"bbox_index", {{"min", ivec(g.indexMin)}, {"max", ivec(g.indexMax)}}},
            {"min", g.min},
            {"max", g.max}};
  if (!g.worldBounds.empty())
    j["bbox_world"] = {{"min", vec(g.worldBounds.lo)}, {"max", vec(g.worldBounds.hi)}};
  else
    j["bbox_world"] = nullptr;
  if (g.type != "float") {
    j["min_component"] = vec(g.minVec);
    j["max_component"] = vec(g.maxVec);
  }
  return j;
}

}  // namespace

Json describeScene(const Scene& scene, const std::vector<int>& requested, const RunContext& ctx) {
  std::vector<int> frames = requested;
  if (frames.empty()) frames.push_back(scene.frameStart + (scene.frameEnd - scene.frameStart) / 2);
  for (int f : frames)
    if (f < scene.frameStart || f > scene.frameEnd)
      throw InputError(fmt::format("frame {} is outside the scene's range {}–{}", f, scene.frameStart, scene.frameEnd),
                       {.file = scene.origin, .frame = f});

  Json j;
  j["scene"] = scene.name;
  j["origin"] = scene.origin;
  j["frames"] = {
      {"start", scene.frameStart}, {"end", scene.frameEnd}, {"count", scene.frameCount()}, {"fps", scene.fps}};
  j["medium"] = {{"present", scene.hasMedium()},
                 {"albedo", vec(scene.medium.albedo)},
                 {"albedo_from", scene.medium.albedoFromColorGrids ? "color_grids" : "constant"},
                 {"phase", {{"g1", scene.medium.g1}, {"g2", scene.medium.g2}, {"blend", scene.medium.gBlend}}},
                 {"extinction_scale", scene.extinctionScale},
                 {"emission",
                  {{"model", emissionName(scene.medium.emission)},
                   {"channel", scene.medium.emissionChannel},
                   {"scale", scene.medium.emissionScale}}}};
  if (scene.volume) {
    Json vol = {{"source", scene.volume->describe()}, {"channels", scene.volume->channels()}};
    Json perFrame = Json::array();
    for (int f : frames) {
      Json grids = Json::array();
      for (const GridInfo& g : scene.volume->inspect(f, ctx)) grids.push_back(gridJson(g));
      perFrame.push_back({{"frame", f}, {"grids", grids}});
    }
    vol["frames"] = perFrame;
    j["volume"] = vol;
  } else {
    j["volume"] = nullptr;
  }
  Json cams = Json::array();
  for (int f : frames) {
    Camera c = scene.camera.at(f);
    cams.push_back({{"frame", f},
                    {"position", vec(c.position())},
                    {"forward", vec(c.forward())},
                    {"up", vec(c.up())},
                    {"fov_deg", c.fovDeg},
                    {"sensor_fit", fitName(c.fit)},
                    {"shift", {c.shift.x, c.shift.y}},
                    {"width", c.width},
                    {"height", c.height}});
  }
  j["cameras"] = {{"animated", scene.camera.animated()}, {"frames", cams}};
  Json lights = Json::array();
  for (const LightTrack& t : scene.lights) {
    Light l = t.at(frames.front());
    Json lj = {{"name", l.name},
               {"type", lightTypeName(l.type)},
               {"color", vec(l.color)},
               {"intensity", l.intensity},
               {"animated", t.animated()}};
    if (l.type == LightType::Point) lj["position"] = vec(l.position), lj["inverse_square"] = l.inverseSquare;
    if (l.type == LightType::Directional) lj["direction"] = vec(l.direction);
    lights.push_back(lj);
  }
  j["lights"] = lights;
  Json surfaces = Json::array();
  for (const Surface& s : scene.surfaces) {
    TriangleMesh m = s.source->mesh(frames.front());
    Box3 b = m.bounds();
    surfaces.push_back({{"name", s.name},
                        {"object_id", s.objectId},
                        {"source", s.source->describe()},
                        {"animated", s.source->animated()},
                        {"color", vec(s.color)},
                        {"vertices", m.positions.size()},
                        {"triangles", m.triangles.size()},
                        {"bbox_world", {{"min", vec(b.lo)}, {"max", vec(b.hi)}}}});
  }
  j["surfaces"] = surfaces;
  j["background"] = vec(scene.background);
  return j;
}

std::string formatSceneDescription(const Json& j) {
  std::ostringstream o;
  auto v3 = [](const Json& a) {
    return fmt::format("({:.4g}, {:.4g}, {:.4g})", a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  };
  o << fmt::format("scene      {}  ({})\n", j["scene"].get<std::string>(), j["origin"].get<std::string>());
  o << fmt::format("frames     {}–{}  ({} frames at {} fps)\n", j["frames"]["start"].get<int>(),
                   j["frames"]["end"].get<int>(), j["frames"]["count"].get<int>(), j["frames"]["fps"].get<double>());
  if (!j["volume"].is_null()) {
    const Json& m = j["medium"];
    o << fmt::format("medium     albedo {}  g {}  extinction scale {}  emission {}\n",
                     m["albedo_from"] == "color_grids" ? std::string("from the colour grids") : v3(m["albedo"]),
                     m["phase"]["g1"].get<double>(), m["extinction_scale"].get<double>(),
                     m["emission"]["model"].get<std::string>());
    o << fmt::format("volume     {}\n", j["volume"]["source"].get<std::string>());
    for (const Json& f : j["volume"]["frames"]) {
      o << fmt::format("  frame {}\n", f["frame"].get<int>());
      o << fmt::format("    {:<14} {:<10} {:<6} {:<10} {:>9}  {:<44} {:>12} {:>12}\n", "grid", "channel", "type",
                       "class", "voxels", "world bbox", "min", "max");
      for (const Json& g : f["grids"]) {
        std::string box = g["bbox_world"].is_null()
                              ? "(empty)"
                              : fmt::format("{}–{}", v3(g["bbox_world"]["min"]), v3(g["bbox_world"]["max"]));
        o << fmt::format("    {:<14} {:<10} {:<6} {:<10} {:>9}  {:<44} {:>12.6g} {:>12.6g}\n",
                         g["name"].get<std::string>(), g["channel"].get<std::string>(), g["type"].get<std::string>(),
                         g["class"].get<std::string>(), g["active_voxels"].get<std::int64_t>(), box,
                         g["min"].get<double>(), g["max"].get<double>());
        if (g["non_finite"].get<std::int64_t>() > 0)
          o << fmt::format("      {} non-finite voxels\n", g["non_finite"].get<std::int64_t>());
        if (g.value("outlier_voxels", std::int64_t(0)) > 0)
          o << fmt::format("      {} active voxels in {} group(s) far from the medium, outside the box shown\n",
                           g["outlier_voxels"].get<std::int64_t>(), g["outlier_groups"].get<int>());
      }
    }
  } else {
    o << "volume     none (surfaces only)\n";
  }
  for (const Json& c : j["cameras"]["frames"])
    o << fmt::format("camera     frame {}: position {} forward {} fov {:.4g}° ({}) {}×{}{}\n", c["frame"].get<int>(),
                     v3(c["position"]), v3(c["forward"]), c["fov_deg"].get<double>(),
                     c["sensor_fit"].get<std::string>(), c["width"].get<int>(), c["height"].get<int>(),
                     j["cameras"]["animated"].get<bool>() ? " (animated)" : "");
  for (const Json& l : j["lights"]) {
    std::string where = l.contains("position")    ? " at " + v3(l["position"])
                        : l.contains("direction") ? " along " + v3(l["direction"])
                                                  : "";
    o << fmt::format("light      {} ({}){} colour {} × {}{}\n", l["name"].get<std::string>(),
                     l["type"].get<std::string>(), where, v3(l["color"]), l["intensity"].get<double>(),
                     l["animated"].get<bool>() ? " (animated)" : "");
  }
  for (const Json& s : j["surfaces"])
    o << fmt::format("surface    {} (id {}): {}, {} triangles{}\n", s["name"].get<std::string>(),
                     s["object_id"].get<int>(), s["source"].get<std::string>(), s["triangles"].get<std::size_t>(),
                     s["animated"].get<bool>() ? " (animated)" : "");
  return o.str();
}

}  // namespace plume::scene
