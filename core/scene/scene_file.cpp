// Plume scene files and the Blender data exports. Schema: docs/formats.md ("Scene files").
#include "scene/scene_file.h"

#include <cmath>
#include <string_view>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/release_import.h"
#include "scene/surface_source.h"
#include "scene/vdb_source.h"
#include "util/log.h"

namespace plume::scene {
namespace {

using json::Json;
using json::Reader;

std::string resolvePath(const std::filesystem::path& baseDir, const std::string& p) {
  std::filesystem::path path(p);
  if (path.is_absolute() || baseDir.empty()) return path.string();
  return (baseDir / path).lexically_normal().string();
}

/// An affine transform given as a row-major 4x4 "matrix", or as translate/rotate_deg/scale
/// (applied scale, then rotation X→Y→Z, then translation — Blender's XYZ Euler order).
glm::dmat4 readTransform(const Reader& r) {
  if (r.isArray()) return r.mat4RowMajor();
  if (auto m = r.find("matrix")) {
    glm::dmat4 out = m->mat4RowMajor();
    r.finish();
    return out;
  }
  glm::dvec3 t = r.vec3("translate", glm::dvec3(0.0));
  glm::dvec3 rot = r.vec3("rotate_deg", glm::dvec3(0.0));
  glm::dvec3 s(1.0);
  if (auto sr = r.find("scale")) s = sr->isNumber() ? glm::dvec3(sr->number()) : sr->vec3();
  r.finish();
  glm::dmat4 m = glm::translate(glm::dmat4(1.0), t);
  m = glm::rotate(m, glm::radians(rot.z), glm::dvec3(0, 0, 1));
  m = glm::rotate(m, glm::radians(rot.y), glm::dvec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(rot.x), glm::dvec3(1, 0, 0));
  return glm::scale(m, s);
}

SensorFit readSensorFit(const Reader& r) {
  switch (json::choose(r, {"auto", "horizontal", "vertical"})) {
    case 1: return SensorFit::Horizontal;
    case 2: return SensorFit::Vertical;
    default: return SensorFit::Auto;
  }
}

/// Camera intrinsics shared by every frame; per-frame entries may override them.
struct CameraDefaults {
  Camera cam;
};

/// Reads intrinsics present in `r` into `cam` (fov_deg, or focal_length_mm + sensor_mm).
void readIntrinsics(const Reader& r, Camera& cam) {
  if (auto fit = r.find("sensor_fit")) cam.fit = readSensorFit(*fit);
  if (auto fov = r.find("fov_deg")) cam.fovDeg = fov->number();
  if (auto f = r.find("focal_length_mm")) {
    double sensor = r.number("sensor_mm", 36.0);
    if (f->number() <= 0.0) f->fail("focal length must be positive");
    if (sensor <= 0.0) r.at("sensor_mm").fail("sensor size must be positive");
    cam.fovDeg = glm::degrees(2.0 * std::atan(sensor / (2.0 * f->number())));
  } else {
    r.ignore("sensor_mm");
  }
  if (auto s = r.find("shift")) cam.shift = s->vec2();
  if (auto c = r.find("clip")) {
    glm::dvec2 clip = c->vec2();
    cam.clipNear = clip.x;
    cam.clipFar = clip.y;
  }
}

/// Pose: "matrix_world" (row-major camera-to-world) or position/look_at/up.
void readPose(const Reader& r, Camera& cam) {
  if (auto m = r.find("matrix_world")) {
    cam.cameraToWorld = m->mat4RowMajor();
    return;
  }
  auto pos = r.find("position");
  auto target = r.find("look_at");
  if (!pos || !target) r.fail("a camera needs 'matrix_world' or both 'position' and 'look_at'");
  glm::dvec3 up = r.vec3("up", glm::dvec3(0, 0, 1));
  Camera posed = Camera::lookAt(pos->vec3(), target->vec3(), up, 1.0, cam.width, cam.height);
  cam.cameraToWorld = posed.cameraToWorld;
}

CameraTrack readCamera(const Reader& r, const std::filesystem::path& baseDir) {
  Camera base;
  base.width = r.integer("width", 512);
  base.height = r.integer("height", 512);
  readIntrinsics(r, base);
  auto readKey = [&](const Reader& k, int* frame) {
    Camera cam = base;
    *frame = k.at("frame").integer();
    readIntrinsics(k, cam);
    readPose(k, cam);
    k.finish();
    cam.validate(k.path());
    return cam;
  };
  if (auto release = r.find("release_files")) {
    // The official release's camera_NNN.json sequence (spec/formats.md §4).
    int first = r.at("first_frame").integer();
    int last = r.at("last_frame").integer();
    std::vector<Camera> cams;
    for (int f = first; f <= last; ++f) {
      Camera cam =
          readReleaseCamera(expandFramePattern(resolvePath(baseDir, release->string()), f), base.width, base.height);
      cam.validate(fmt::format("{} (frame {})", release->path(), f));
      cams.push_back(cam);
    }
    r.finish();
    if (cams.empty()) r.fail("camera 'release_files' range is empty");
    return CameraTrack::perFrame(first, std::move(cams));
  }
  if (auto frames = r.find("frames")) {
    std::vector<Camera> cams;
    int first = 0;
    for (std::size_t i = 0; i < frames->size(); ++i) {
      int frame = 0;
      Camera cam = readKey((*frames)[i], &frame);
      if (i == 0) first = frame;
      if (frame != first + int(i))
        (*frames)[i].at("frame").fail(
            fmt::format("expected frame {} (per-frame cameras must be consecutive)", first + int(i)));
      cams.push_back(cam);
    }
    if (cams.empty()) frames->fail("camera 'frames' is empty");
    r.finish();
    return CameraTrack::perFrame(first, std::move(cams));
  }
  if (auto keys = r.find("keyframes")) {
    std::vector<std::pair<int, Camera>> out;
    for (std::size_t i = 0; i < keys->size(); ++i) {
      int frame = 0;
      Camera cam = readKey((*keys)[i], &frame);
      if (!out.empty() && frame <= out.back().first)
        (*keys)[i].at("frame").fail("keyframes must have increasing frame numbers");
      out.push_back({frame, cam});
    }
    if (out.empty()) keys->fail("camera 'keyframes' is empty");
    r.finish();
    return CameraTrack::keyframed(std::move(out));
  }
  readPose(r, base);
  r.finish();
  base.validate(r.path());
  return CameraTrack(base);
}

Light readLightFields(const Reader& r, Light light) {
  if (auto t = r.find("type")) {
    switch (json::choose(*t, {"point", "directional", "sun", "ambient"})) {
      case 0: light.type = LightType::Point; break;
      case 1:
      case 2: light.type = LightType::Directional; break;
      default: light.type = LightType::Ambient; break;
    }
  }
  light.name = r.string("name", light.name);
  if (auto p = r.find("position")) light.position = p->vec3();
  if (auto d = r.find("direction")) {
    glm::dvec3 dir = d->vec3();
    if (glm::length(dir) < 1e-12) d->fail("light direction must not be zero");
    light.direction = glm::normalize(dir);
  }
  if (auto c = r.find("color")) light.color = c->vec3();
  light.intensity = r.number("intensity", light.intensity);
  light.inverseSquare = r.boolean("inverse_square", light.inverseSquare);
  if (light.intensity < 0.0) r.at("intensity").fail("light intensity must be ≥ 0");
  return light;
}

LightTrack readLight(const Reader& r) {
  Light base = readLightFields(r, Light{});
  if (auto keys = r.find("keyframes")) {
    std::vector<std::pair<int, Light>> out;
    for (std::size_t i = 0; i < keys->size(); ++i) {
      Reader k = (*keys)[i];
      int frame = k.at("frame").integer();
      if (!out.empty() && frame <= out.back().first) k.at("frame").fail("keyframes must have increasing frame numbers");
      out.push_back({frame, readLightFields(k, base)});
      k.finish();
    }
    r.finish();
    if (out.empty()) keys->fail("light 'keyframes' is empty");
    return LightTrack::keyframed(std::move(out));
  }
  r.finish();
  return LightTrack(base);
}

Medium readMedium(const Reader& r, double* extinctionScale) {
  Medium m;
  if (auto a = r.find("albedo")) m.albedo = a->isNumber() ? glm::dvec3(a->number()) : a->vec3();
  if (auto a = r.find("albedo_from")) m.albedoFromColorGrids = json::choose(*a, {"constant", "color_grids"}) == 1;
  if (auto g = r.find("g")) m.g1 = g->number();
  if (auto ph = r.find("phase")) {
    m.g1 = ph->number("g1", 0.0);
    m.g2 = ph->number("g2", 0.0);
    m.gBlend = ph->number("blend", 0.0);
    ph->finish();
  }
  for (double g : {m.g1, m.g2})
    if (!(g > -1.0 && g < 1.0)) r.fail(fmt::format("Henyey–Greenstein g must be in (-1, 1), got {}", g));
  if (!(m.gBlend >= 0.0 && m.gBlend <= 1.0)) r.fail("phase blend must be in [0, 1]");
  *extinctionScale = r.number("extinction_scale", *extinctionScale);
  if (!(*extinctionScale >= 0.0)) r.at("extinction_scale").fail("extinction scale must be ≥ 0");
  if (auto e = r.find("emission")) {
    switch (json::choose(e->at("model"), {"none", "planck", "cycles_blackbody"})) {
      case 1: m.emission = Medium::Emission::Planck; break;
      case 2: m.emission = Medium::Emission::CyclesBlackbody; break;
      default: m.emission = Medium::Emission::None; break;
    }
    m.emissionScale = e->number("scale", 1.0);
    m.emissionChannel = e->string("channel", "temperature");
    m.blackbodyScale = e->number("temperature_scale", 1.0);
    m.blackbodyOffset = e->number("temperature_offset", 0.0);
    m.emissionThreshold = e->number("threshold", 0.0);
    e->finish();
  }
  r.finish();
  return m;
}

VolumeUnits readUnits(const Reader& r) {
  VolumeUnits u;
  u.velocityScale = r.number("velocity_scale", 1.0);
  u.temperatureScale = r.number("temperature_scale", 1.0);
  u.temperatureOffset = r.number("temperature_offset", 0.0);
  r.finish();
  return u;
}

std::shared_ptr<const VolumeSource> readVolume(const Reader& r, const std::filesystem::path& baseDir) {
  int type = json::choose(r.at("type"), {"vdb", "release_hdf5"});
  VolumeUnits units;
  if (auto u = r.find("units")) units = readUnits(*u);
  int offset = r.integer("file_frame_offset", 0);
  if (type == 0) {
    VdbSequenceOptions o;
    o.pattern = resolvePath(baseDir, r.at("files").string());
    o.fileFrameOffset = offset;
    o.units = units;
    if (auto g = r.find("grids"))
      for (const std::string& key : g->keys()) o.gridMapping[key] = g->at(key).string();
    if (auto w = r.find("world_from_file")) o.worldFromFile = readTransform(*w);
    if (auto v = r.find("velocity_layout")) {
      json::choose(*v, {"auto", "staggered", "centred"});
      o.velocityLayout = v->string();
    }
    if (auto nf = r.find("non_finite")) {
      o.nonFinite = NonFinitePolicy(json::choose(*nf, {"error", "zero", "clamp"}));
    }
    if (auto out = r.find("outliers"))
      o.outliers.policy = OutlierOptions::Policy(json::choose(*out, {"clip", "keep", "error"}));
    if (auto f = r.find("outlier_fraction")) {
      o.outliers.fraction = f->number();
      if (!(o.outliers.fraction >= 0.0 && o.outliers.fraction <= 1.0)) f->fail("outlier_fraction must lie in [0, 1]");
    }
    r.finish();
    return makeVdbSequence(std::move(o));
  }
  ReleaseVolumeOptions o;
  o.densityPattern = resolvePath(baseDir, r.at("density").string());
  if (auto t = r.find("temperature")) o.temperaturePattern = resolvePath(baseDir, t->string());
  if (auto v = r.find("velocity")) {
    if (v->size() != 3) v->fail("velocity needs three patterns [vx, vy, vz]");
    for (int i = 0; i < 3; ++i) o.velocityPattern[i] = resolvePath(baseDir, (*v)[i].string());
  }
  o.fileFrameOffset = offset;
  o.units = units;
  r.finish();
  return makeReleaseVolumeSequence(std::move(o));
}

Surface readSurface(const Reader& r, const std::filesystem::path& baseDir, int objectId) {
  Surface s;
  s.name = r.string("name", fmt::format("surface{}", objectId));
  s.objectId = objectId;
  if (auto c = r.find("color")) s.color = c->vec3();
  glm::dmat4 transform(1.0);
  if (auto t = r.find("transform")) transform = readTransform(*t);
  auto obj = r.find("obj");
  auto seq = r.find("obj_sequence");
  if (bool(obj) == bool(seq)) r.fail("a surface needs exactly one of 'obj' (static) or 'obj_sequence' (per frame)");
  if (obj)
    s.source = makeObjSurface(resolvePath(baseDir, obj->string()), transform, false, 0);
  else
    s.source = makeObjSurface(resolvePath(baseDir, seq->string()), transform, true, r.integer("file_frame_offset", 0));
  r.finish();
  return s;
}

}  // namespace

Scene sceneFromJson(const Json& doc, const std::string& file, const std::filesystem::path& baseDir) {
  Reader r(doc, file);
  int version = r.at("plume_scene").integer();
  if (version < 1 || version > kSceneFileVersion)
    r.at("plume_scene")
        .fail(fmt::format("unsupported scene-file version {} (this Plume reads 1–{})", version, kSceneFileVersion));
  Scene s;
  s.origin = file;
  s.name = r.string("name", std::filesystem::path(file).parent_path().filename().string());
  Reader frames = r.at("frames");
  s.frameStart = frames.at("start").integer();
  s.frameEnd = frames.at("end").integer();
  s.fps = frames.number("fps", 24.0);
  frames.finish();
  if (s.frameEnd < s.frameStart) r.at("frames").fail("frame 'end' is before 'start'");
  // Per-frame work and records are sized by the range: a damaged 'end' must not size them.
  if (double(s.frameEnd) - double(s.frameStart) + 1.0 > kMaxFrames)
    r.at("frames").fail(fmt::format("{:.0f} frames ({}–{}) are more than a shot has (at most {}); is 'end' right?",
                                    double(s.frameEnd) - double(s.frameStart) + 1.0, s.frameStart, s.frameEnd,
                                    kMaxFrames));
  if (!(s.fps > 0.0)) r.at("frames").at("fps").fail("fps must be positive");
  if (auto v = r.find("volume")) s.volume = readVolume(*v, baseDir);
  if (auto m = r.find("medium")) s.medium = readMedium(*m, &s.extinctionScale);
  s.camera = readCamera(r.at("camera"), baseDir);
  if (auto lights = r.find("lights"))
    for (std::size_t i = 0; i < lights->size(); ++i) s.lights.push_back(readLight((*lights)[i]));
  if (auto rl = r.find("release_lights")) {
    // The official release's light_NNN.json sequence: positions and powers per frame, base
    // colours from its scene_setting.xml given here (spec/formats.md §5).
    std::string pattern = resolvePath(baseDir, rl->at("files").string());
    std::vector<glm::dvec3> colors;
    Reader cr = rl->at("colors");
    for (std::size_t i = 0; i < cr.size(); ++i) colors.push_back(cr[i].vec3());
    rl->finish();
    std::vector<std::vector<std::pair<int, Light>>> keys(colors.size());
    for (int f = s.frameStart; f <= s.frameEnd; ++f) {
      std::vector<Light> ls = readReleaseLights(expandFramePattern(pattern, f), colors);
      for (std::size_t i = 0; i < ls.size() && i < keys.size(); ++i) keys[i].push_back({f, ls[i]});
    }
    for (auto& k : keys) s.lights.push_back(LightTrack::keyframed(std::move(k)));
  }
  if (auto surfaces = r.find("surfaces"))
    for (std::size_t i = 0; i < surfaces->size(); ++i)
      s.surfaces.push_back(readSurface((*surfaces)[i], baseDir, int(i) + 1));
  if (auto b = r.find("background")) s.background = b->vec3();
  r.finish();
  if (!s.volume && s.surfaces.empty()) r.fail("the scene has neither a 'volume' nor 'surfaces'");
  return s;
}

std::string vdbPatternToken(const std::string& text) {
  const std::size_t begin = text.find_first_not_of(" \t\n\"'(");
  if (begin == std::string::npos) return {};
  std::string token = text.substr(begin, text.find_first_of(" \t\n", begin) - begin);
  // Punctuation that ends the phrase, not the path: "x_NNNN.vdb," "x_NNNN.vdb)" "x_NNNN.vdb:".
  while (!token.empty() && std::string_view(",;:.)\"'").find(token.back()) != std::string_view::npos) token.pop_back();
  return token;
}

bool isBlenderDataExport(const Json& j) {
  return j.is_object() && j.contains("domain") && j.contains("vdb_files") && j.contains("camera") &&
         !j.contains("plume_scene");
}

Json convertBlenderDataExport(const Json& j, const std::filesystem::path& file) {
  // Read with the strict reader for typed errors; this format has many descriptive keys, so
  // only the ones used are read and finish() is not called.
  Reader r(j, file.string());
  Json out;
  out["plume_scene"] = kSceneFileVersion;
  out["name"] = r.string("scene", file.parent_path().filename().string());
  out["frames"] = {
      {"start", r.at("frame_start").integer()}, {"end", r.at("frame_end").integer()}, {"fps", r.at("fps").number()}};

  Reader domain = r.at("domain");
  glm::dvec3 voxel = domain.at("voxel_size").vec3();
  glm::dvec3 shift = domain.at("vdb_world_to_blender_world_translation").vec3();
  // "vdb/small_fire_NNNN.vdb (copied from ...)", "vdb/x_NNNN.vdb, frames 1..12: …": the first
  // path token is the pattern.
  std::string files = vdbPatternToken(r.at("vdb_files").string());
  if (files.empty()) r.at("vdb_files").fail("names no file pattern");
  if (std::size_t n = files.find("NN"); n != std::string::npos) {
    std::size_t end = files.find_first_not_of('N', n);
    files.replace(n, end - n, std::string(end - n, '#'));
  }
  double timeScale = domain.number("time_scale", 1.0);
  Json volume = {
      {"type", "vdb"},
      {"files", files},
      {"world_from_file", {{"translate", {shift.x, shift.y, shift.z}}}},
      // Mantaflow velocity: cells per Mantaflow time unit; m/s = v · Δx · 2.5 · time_scale
      // (one frame is 2.5/fps time units; see ../shared/data/README.md).
      // Mantaflow heat is dimensionless (ambient 0): mapped to 300 K + 1000 K × heat.
      {"units",
       {{"velocity_scale", voxel.x * 2.5 * timeScale}, {"temperature_scale", 1000.0}, {"temperature_offset", 300.0}}},
      {"velocity_layout", "staggered"}};
  out["volume"] = volume;

  Reader mat = r.at("volume_material");
  // The material reads the fluid's colour grids only when its colour comes from an attribute.
  const bool colorAttribute = !mat.string("color_attribute", "").empty();
  Json medium = {{"albedo", mat.at("color").raw()},
                 {"albedo_from", colorAttribute ? "color_grids" : "constant"},
                 {"g", mat.number("anisotropy", 0.0)},
                 {"extinction_scale", mat.number("density", 1.0)}};
  double blackbody = mat.number("blackbody_intensity", 0.0);
  if (blackbody > 0.0) {
    // Blender derives its render temperature from flame: flame > 0.01 ?
    // ignition + flame · (max − ignition) : 0, multiplied by the material's temperature (K).
    double ignition = domain.number("flame_ignition", 1.5);
    double maxTemp = domain.number("flame_max_temp", 3.0);
    double kelvin = mat.number("temperature", 1000.0);
    medium["emission"] = {{"model", "cycles_blackbody"},
                          {"channel", "flame"},
                          {"scale", blackbody},
                          {"temperature_scale", kelvin * (maxTemp - ignition)},
                          {"temperature_offset", kelvin * ignition},
                          {"threshold", 0.01}};
  }
  out["medium"] = medium;

  Reader cam = r.at("camera");
  Json camera = {{"width", cam.at("width").integer()},
                 {"height", cam.at("height").integer()},
                 {"sensor_fit", "vertical"},
                 {"fov_deg", cam.at("vfov_deg").number()},
                 {"clip", {cam.number("clip_start", 0.1), cam.number("clip_end", 100.0)}}};
  Json frames = Json::array();
  Reader camFrames = cam.at("frames");
  for (std::size_t i = 0; i < camFrames.size(); ++i) {
    Reader f = camFrames[i];
    frames.push_back({{"frame", f.at("frame").integer()}, {"matrix_world", f.at("matrix_world").raw()}});
  }
  camera["frames"] = frames;
  out["camera"] = camera;

  Json lights = Json::array();
  if (auto ls = r.find("lights")) {
    for (std::size_t i = 0; i < ls->size(); ++i) {
      Reader l = (*ls)[i];
      std::string type = l.at("type").string();
      Json light = {{"name", l.string("name", fmt::format("light{}", i))},
                    {"color", l.at("color").raw()},
                    {"intensity", l.number("strength", 1.0)}};
      if (type == "SUN") {
        light["type"] = "directional";
        light["direction"] = l.at("direction").raw();
      } else if (type == "POINT") {
        light["type"] = "point";
        glm::dmat4 m = l.at("matrix_world").mat4RowMajor();
        light["position"] = {m[3][0], m[3][1], m[3][2]};
        light["inverse_square"] = true;
        // Blender's point-light power P (W) is a radiant intensity of P / (4π²) W/sr in Cycles
        // (as resources/blender/export_plume_scene.py writes it).
        light["intensity"] = l.number("strength", 1.0) / (4.0 * M_PI * M_PI);
      } else {
        l.at("type").fail(fmt::format("light type '{}' is not supported (SUN, POINT)", type));
      }
      lights.push_back(light);
    }
  }
  if (auto world = r.find("world")) {
    glm::dvec3 c = world->at("color").vec3() * world->number("strength", 1.0);
    lights.push_back({{"name", "World"}, {"type", "ambient"}, {"color", {c.x, c.y, c.z}}, {"intensity", 1.0}});
    out["background"] = {c.x, c.y, c.z};
  }
  out["lights"] = lights;
  if (auto ob = r.find("obstacle"); ob && !ob->raw().is_null()) {
    // A collision object: its OBJ beside the export is already in world space (matrix_world
    // applied), so no transform; rendered as a Lambert surface of the material's colour.
    Json surface = {{"name", ob->string("name", "obstacle")}, {"obj", ob->at("obj").string()}};
    if (auto m = ob->find("material"); m && m->has("color")) surface["color"] = m->at("color").raw();
    out["surfaces"] = Json::array({surface});
  }
  return out;
}

Scene readSceneFile(const std::filesystem::path& file) {
  Json doc = json::parseFile(file, json::kSceneFile);
  std::filesystem::path baseDir = file.parent_path();
  if (isBlenderDataExport(doc)) {
    Scene s = sceneFromJson(convertBlenderDataExport(doc, file), file.string(), baseDir);
    s.origin = file.string();
    return s;
  }
  if (!doc.is_object() || !doc.contains("plume_scene"))
    throw InputError("not a Plume scene file (no 'plume_scene' version key) nor a Blender data export",
                     {.file = file.string()});
  return sceneFromJson(doc, file.string(), baseDir);
}

}  // namespace plume::scene
