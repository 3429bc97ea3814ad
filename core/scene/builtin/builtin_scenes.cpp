#include "scene/builtin/builtin_scenes.h"

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include <glm/gtc/constants.hpp>

#include "scene/builtin/smoke_solver.h"
#include "scene/surface_source.h"
#include "util/parallel.h"

namespace plume::scene::builtin {
namespace {

constexpr const char* kPrefix = "builtin:";

/// `key=value` options of one builtin; every key must be known and every value well-formed.
class Options {
 public:
  Options(const BuiltinInfo& info, const std::string& query, const std::string& spec) : info_(info), spec_(spec) {
    std::stringstream ss(query);
    std::string item;
    while (std::getline(ss, item, '&')) {
      if (item.empty()) continue;
      std::size_t eq = item.find('=');
      if (eq == std::string::npos) fail(fmt::format("option '{}' needs a value (key=value)", item));
      std::string key = item.substr(0, eq);
      bool known = false;
      for (const auto& o : info_.options) known |= o.key == key;
      if (!known) {
        std::string list;
        for (const auto& o : info_.options) list += (list.empty() ? "" : ", ") + o.key;
        fail(fmt::format("unknown option '{}' for builtin:{} (options: {})", key, info_.name, list));
      }
      values_[key] = item.substr(eq + 1);
    }
  }

  std::string text(const std::string& key) const {
    if (auto it = values_.find(key); it != values_.end()) return it->second;
    for (const auto& o : info_.options)
      if (o.key == key) return o.defaultValue;
    throw InternalError("builtin option without a default: " + key);
  }
  double number(const std::string& key, double lo, double hi) const {
    std::string t = text(key);
    double v = 0.0;
    auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || ptr != t.data() + t.size()) fail(fmt::format("option '{}': '{}' is not a number", key, t));
    if (!(v >= lo && v <= hi)) fail(fmt::format("option '{}': {} is outside [{}, {}]", key, t, lo, hi));
    return v;
  }
  int integer(const std::string& key, int lo, int hi) const {
    double v = number(key, lo, hi);
    if (v != std::floor(v)) fail(fmt::format("option '{}': {} is not an integer", key, v));
    return int(v);
  }
  int choice(const std::string& key, const std::vector<std::string>& allowed) const {
    std::string t = text(key);
    for (std::size_t i = 0; i < allowed.size(); ++i)
      if (allowed[i] == t) return int(i);
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(fmt::format("option '{}': '{}' is not one of {}", key, t, list));
  }
  std::vector<double> numbers(const std::string& key) const {
    std::vector<double> out;
    std::stringstream ss(text(key));
    std::string item;
    while (std::getline(ss, item, ',')) {
      double v = 0.0;
      auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
      if (ec != std::errc() || ptr != item.data() + item.size() || !(v >= 0.0) || !std::isfinite(v))
        fail(fmt::format("option '{}': '{}' is not a non-negative number", key, item));
      out.push_back(v);
    }
    return out;
  }
  [[noreturn]] void fail(const std::string& message) const { throw InputError(message, {.file = spec_}); }

 private:
  const BuiltinInfo& info_;
  std::string spec_;
  std::map<std::string, std::string> values_;
};

const std::vector<BuiltinOption> kSolverOptions = {
    {"res", "64", "cells along each axis of the cubic domain (8–256)"},
    {"frames", "120", "number of frames (1–2000)"},
    {"fps", "24", "frames per second"},
    {"advection", "maccormack", "semi-lagrangian | maccormack"},
    {"pressure", "pcg", "pcg | multigrid"},
    {"vorticity", "0.3", "vorticity confinement strength"},
    {"substeps", "2", "solver steps per frame"},
    {"width", "512", "image width in pixels"},
    {"height", "512", "image height in pixels"},
    {"extinction_scale", "12", "extinction per unit density per world unit"},
};

std::vector<BuiltinOption> with(std::vector<BuiltinOption> base, std::vector<BuiltinOption> extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

Light directional(std::string name, glm::dvec3 dir, glm::dvec3 color, double intensity) {
  Light l;
  l.name = std::move(name);
  l.type = LightType::Directional;
  l.direction = glm::normalize(dir);
  l.color = color;
  l.intensity = intensity;
  return l;
}

Light ambient(glm::dvec3 color) {
  Light l;
  l.name = "ambient";
  l.type = LightType::Ambient;
  l.color = color;
  return l;
}

/// Camera orbiting `center` at `radius`, `height` above it, azimuth linear over the frames.
CameraTrack orbitCamera(int frames, const glm::dvec3& center, double radius, double height, double az0Deg,
                        double az1Deg, double vfovDeg, int width, int height_) {
  std::vector<Camera> cams;
  for (int f = 1; f <= frames; ++f) {
    double t = frames > 1 ? double(f - 1) / double(frames - 1) : 0.0;
    double az = glm::radians(az0Deg + t * (az1Deg - az0Deg));
    glm::dvec3 pos = center + glm::dvec3(radius * std::cos(az), radius * std::sin(az), height);
    cams.push_back(Camera::lookAt(pos, center, {0, 0, 1}, vfovDeg, width, height_));
  }
  return CameraTrack::perFrame(1, std::move(cams));
}

SmokeOptions solverOptions(const Options& o) {
  SmokeOptions s;
  s.resolution = o.integer("res", 8, 256);
  s.frames = o.integer("frames", 1, 2000);
  s.fps = o.number("fps", 1.0, 1000.0);
  s.advection =
      o.choice("advection", {"semi-lagrangian", "maccormack"}) == 0 ? Advection::SemiLagrangian : Advection::MacCormack;
  s.pressure = o.choice("pressure", {"pcg", "multigrid"}) == 0 ? PressureSolver::Pcg : PressureSolver::Multigrid;
  s.vorticity = o.number("vorticity", 0.0, 10.0);
  s.substeps = o.integer("substeps", 1, 16);
  return s;
}

void finishSmokeScene(Scene& s, const Options& o, const SmokeOptions& so) {
  s.frameStart = 1;
  s.frameEnd = so.frames;
  s.fps = so.fps;
  s.extinctionScale = o.number("extinction_scale", 0.0, 1e9);
  s.camera = orbitCamera(so.frames, {0, 0, 1}, 5.2, 0.3, -110.0, -50.0, 36.0, o.integer("width", 16, 8192),
                         o.integer("height", 16, 8192));
}

Scene risingSmoke(const Options& o, const RunContext& ctx, bool fire) {
  SmokeOptions so = solverOptions(o);
  so.fire = fire;
  Scene s;
  s.name = fire ? "fire" : "rising-smoke";
  s.volume = makeSmokeSource(so, ctx);
  finishSmokeScene(s, o, so);
  if (fire) {
    s.medium.albedo = glm::dvec3(0.55);
    s.medium.emission = Medium::Emission::Planck;
    s.medium.emissionChannel = channel::kTemperature;
    s.medium.emissionScale = o.number("emission_scale", 0.0, 1e9);
    s.lights.push_back(LightTrack(directional("key", {0.6, 0.5, -0.62}, {1.0, 0.86, 0.7}, 0.6)));
    s.lights.push_back(LightTrack(ambient({0.03, 0.03, 0.035})));
  } else {
    s.medium.albedo = glm::dvec3(0.9);
    s.medium.g1 = 0.2;
    // Warm key from the upper left front, cool fill from the right, neutral rim from behind.
    s.lights.push_back(LightTrack(directional("key", {0.55, 0.62, -0.56}, {1.5, 1.04, 0.34}, 1.0)));
    s.lights.push_back(LightTrack(directional("fill", {-0.8, 0.3, -0.1}, {0.21, 0.36, 1.35}, 0.6)));
    s.lights.push_back(LightTrack(directional("rim", {0.2, -0.9, -0.3}, {0.57, 0.57, 0.57}, 1.0)));
  }
  s.background = glm::dvec3(0.0);
  return s;
}

Scene hybrid(const Options& o, const RunContext& ctx) {
  SmokeOptions so = solverOptions(o);
  SphereObstacle obstacle{{0.0, 0.0, 0.95}, 0.32};
  so.obstacle = obstacle;
  Scene s;
  s.name = "hybrid";
  s.volume = makeSmokeSource(so, ctx);
  finishSmokeScene(s, o, so);
  s.medium.albedo = glm::dvec3(0.9);
  Surface ball;
  ball.name = "ball";
  ball.color = {0.75, 0.35, 0.2};
  ball.objectId = 1;
  TriangleMesh mesh = makeUvSphere(obstacle.center, obstacle.radius, 24, 48);
  ball.source = makeProceduralSurface(
      "UV sphere (the solver's obstacle)", [mesh](int) { return mesh; }, false);
  s.surfaces.push_back(ball);
  s.lights.push_back(LightTrack(directional("key", {0.55, 0.62, -0.56}, {1.2, 1.0, 0.8}, 1.0)));
  s.lights.push_back(LightTrack(directional("fill", {-0.8, 0.3, -0.1}, {0.3, 0.4, 0.9}, 0.5)));
  s.lights.push_back(LightTrack(ambient({0.05, 0.05, 0.06})));
  return s;
}

/// The analytic ball as a volume source: a static density (times a per-frame schedule value).
class BallSource final : public VolumeSource {
 public:
  BallSource(DenseGrid density, std::vector<double> schedule, int firstFrame, int frames)
      : density_(std::move(density)), schedule_(std::move(schedule)), firstFrame_(firstFrame), frames_(frames) {}

  std::string describe() const override {
    return fmt::format("analytic ball, {}³ cells, {} density stage(s)", density_.dims().x, schedule_.size());
  }
  std::vector<std::string> channels() const override { return {channel::kDensity}; }

  /// Density multiplier of a frame: the schedule split into equal consecutive stages.
  double stageValue(int frame) const {
    int i = std::clamp(frame - firstFrame_, 0, frames_ - 1);
    std::size_t stage = std::min(schedule_.size() - 1, std::size_t(i) * schedule_.size() / std::size_t(frames_));
    return schedule_[stage];
  }

  VolumeFrame load(int frame, const RunContext&) const override {
    VolumeFrame f;
    f.frame = frame;
    DenseGrid g = density_;
    float k = float(stageValue(frame));
    for (float& v : g.data()) v *= k;
    f.scalars.emplace(channel::kDensity, std::move(g));
    return f;
  }

  std::vector<GridInfo> inspect(int frame, const RunContext& ctx) const override {
    VolumeFrame f = load(frame, ctx);
    return {describeDenseGrid(channel::kDensity, channel::kDensity, f.scalars.at(channel::kDensity), "fog volume",
                              "analytic")};
  }

 private:
  DenseGrid density_;
  std::vector<double> schedule_;
  int firstFrame_;
  int frames_;
};

/// builtin:sphere's camera and lights (and builtin:surface?shape=sphere's, for the δ-limit check).
Camera sphereCamera(const Options& o) {
  return Camera::lookAt({0, -4.5, 1}, {0, 0, 1}, {0, 0, 1}, 30.0, o.integer("width", 16, 8192),
                        o.integer("height", 16, 8192));
}

void addSphereLights(Scene& s) {
  s.lights.push_back(LightTrack(directional("key", {0.5, 0.7, -0.5}, {1.0, 0.95, 0.9}, 1.0)));
  s.lights.push_back(LightTrack(ambient({0.08, 0.08, 0.1})));
}

Scene sphere(const Options& o) {
  Scene s;
  s.name = "sphere";
  int res = o.integer("res", 8, 512);
  double radius = o.number("radius", 0.05, 0.95);
  int frames = o.integer("frames", 1, 2000);
  std::string profile = o.text("profile");
  o.choice("profile", {"hard", "smooth", "gaussian"});
  std::vector<double> schedule = o.numbers("schedule");
  if (schedule.empty()) o.fail("option 'schedule' needs at least one value");
  if (int(schedule.size()) > frames) o.fail("option 'schedule' has more stages than frames");
  Box3 domain{{-1, -1, 0}, {1, 1, 2}};
  glm::dvec3 center(0, 0, 1);
  s.frameStart = 1;
  s.frameEnd = frames;
  s.fps = 24.0;
  s.extinctionScale = o.number("extinction_scale", 0.0, 1e12);
  s.volume = std::make_shared<BallSource>(makeBallDensity(res, center, radius, profile, domain), schedule, 1, frames);
  s.medium.albedo = glm::dvec3(0.9);
  s.camera = CameraTrack(sphereCamera(o));
  addSphereLights(s);
  return s;
}

Scene surfaces(const Options& o) {
  Scene s;
  s.name = "surface";
  int frames = o.integer("frames", 1, 2000);
  s.frameStart = 1;
  s.frameEnd = frames;
  s.fps = 24.0;
  const double sphereRadius = o.number("radius", 0.05, 0.95);
  const int rings = o.integer("rings", 4, 1024);
  if (o.choice("shape", {"blob-box", "sphere"}) == 1) {
    // The surface counterpart of builtin:sphere: same ball centre, camera and lights, the
    // medium's albedo as colour (paper §4.4: the dense medium converges to this surface).
    s.camera = CameraTrack(sphereCamera(o));
    Surface ball;
    ball.name = "ball";
    ball.color = glm::dvec3(0.9);
    ball.objectId = 1;
    TriangleMesh mesh = makeUvSphere({0, 0, 1}, sphereRadius, rings, 2 * rings);
    ball.source = makeProceduralSurface(
        "UV sphere (builtin:sphere's ball)", [mesh](int) { return mesh; }, false);
    s.surfaces = {ball};
    addSphereLights(s);
    s.background = glm::dvec3(0.0);
    return s;
  }
  s.camera = CameraTrack(Camera::lookAt({0, -4.5, 1.3}, {0, 0, 1}, {0, 0, 1}, 32.0, o.integer("width", 16, 8192),
                                        o.integer("height", 16, 8192)));
  // A blob that breathes and wobbles (vertex order constant over frames), and a static box.
  const TriangleMesh base = makeUvSphere({0, 0, 0}, 1.0, 32, 64);
  const glm::dvec3 blobCenter(-0.55, 0.0, 1.0);
  const double fps = s.fps;
  Surface blob;
  blob.name = "blob";
  blob.color = {0.8, 0.55, 0.35};
  blob.objectId = 1;
  blob.source = makeProceduralSurface(
      "deforming blob (UV sphere with travelling waves)",
      [base, blobCenter, fps](int frame) {
        TriangleMesh m = base;
        double t = double(frame - 1) / fps;
        for (glm::dvec3& p : m.positions) {
          double theta = std::acos(std::clamp(p.z, -1.0, 1.0));
          double phi = std::atan2(p.y, p.x);
          double r = 0.45 * (1.0 + 0.12 * std::sin(3.0 * phi + 2.0 * t) * std::sin(theta) +
                             0.08 * std::sin(4.0 * theta - 3.0 * t));
          p = blobCenter + r * p;
        }
        return m;
      },
      true);
  Surface box;
  box.name = "box";
  box.color = {0.35, 0.5, 0.75};
  box.objectId = 2;
  TriangleMesh boxMesh = makeBox({0.3, -0.3, 0.6}, {0.9, 0.3, 1.2});
  box.source = makeProceduralSurface(
      "static box", [boxMesh](int) { return boxMesh; }, false);
  s.surfaces = {blob, box};
  s.lights.push_back(LightTrack(directional("key", {0.5, 0.7, -0.5}, {1.0, 0.95, 0.9}, 1.0)));
  s.lights.push_back(LightTrack(ambient({0.08, 0.08, 0.1})));
  s.background = glm::dvec3(0.0);
  return s;
}

}  // namespace

const std::vector<BuiltinInfo>& builtinScenes() {
  static const std::vector<BuiltinInfo> kScenes = {
      {"rising-smoke", "buoyant smoke from Plume's solver, orbiting camera, warm key / cool fill / rim lights",
       kSolverOptions},
      {"fire", "the solver with fuel, flame and temperature in Kelvin (blackbody emission)",
       with(kSolverOptions, {{"emission_scale", "1", "multiplier of the blackbody emission"}})},
      {"sphere",
       "static analytic ball; density schedule for exemplar-selection tests",
       {{"res", "64", "cells along each axis (8–512)"},
        {"radius", "0.6", "ball radius in world units (domain is 2 wide)"},
        {"extinction_scale", "10", "extinction per unit density per world unit"},
        {"profile", "hard", "hard | smooth | gaussian"},
        {"frames", "24", "number of frames"},
        {"schedule", "1", "comma-separated density multipliers, one per equal stage of the shot"},
        {"width", "512", "image width"},
        {"height", "512", "image height"}}},
      {"hybrid", "smoke flowing around a solid ball that is also a surface mesh", kSolverOptions},
      {"surface",
       "surfaces only (a deforming blob and a static box), no medium",
       {{"frames", "48", "number of frames"},
        {"width", "512", "image width"},
        {"height", "512", "image height"},
        {"shape", "blob-box",
         "blob-box (deforming blob and box) | sphere (builtin:sphere's ball as a mesh, same camera "
         "and lights)"},
        {"radius", "0.6", "shape=sphere: ball radius in world units (0.05–0.95)"},
        {"rings", "64", "shape=sphere: latitude bands of the UV sphere (4–1024; twice as many segments)"}}},
  };
  return kScenes;
}

DenseGrid makeBallDensity(int resolution, const glm::dvec3& center, double radius, const std::string& profile,
                          const Box3& domain) {
  glm::dvec3 size = domain.size();
  double dx = std::max({size.x, size.y, size.z}) / resolution;
  glm::ivec3 dims = glm::max(glm::ivec3(glm::round(size / dx)), glm::ivec3(1));
  glm::dmat4 m(1.0);
  m[0][0] = m[1][1] = m[2][2] = dx;
  m[3] = glm::dvec4(domain.lo + 0.5 * dx, 1.0);
  DenseGrid g(dims, m, 0.0f);
  const int kind = profile == "hard" ? 0 : profile == "smooth" ? 1 : 2;
  RunContext ctx;
  parallelFor(ctx, 0, dims.z, [&](std::int64_t k) {
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        glm::dvec3 p = glm::dvec3(m * glm::dvec4(i, j, double(k), 1.0));
        double r = glm::length(p - center);
        double v = 0.0;
        if (kind == 0) v = std::clamp(0.5 - (r - radius) / dx, 0.0, 1.0);  // one-voxel anti-aliased edge
        if (kind == 1) v = std::max(0.0, 1.0 - (r / radius) * (r / radius));
        if (kind == 2) v = r < 2.0 * radius ? std::exp(-2.0 * (r / radius) * (r / radius)) : 0.0;
        g.at(i, j, int(k)) = float(v);
      }
  });
  return g;
}

Scene openBuiltinScene(const std::string& spec, const RunContext& ctx) {
  if (spec.rfind(kPrefix, 0) != 0) throw InternalError("not a builtin spec: " + spec);
  std::string rest = spec.substr(std::string(kPrefix).size());
  std::size_t q = rest.find('?');
  std::string name = rest.substr(0, q);
  std::string query = q == std::string::npos ? "" : rest.substr(q + 1);
  for (const BuiltinInfo& info : builtinScenes()) {
    if (info.name != name) continue;
    Options o(info, query, spec);
    Scene s = name == "rising-smoke" ? risingSmoke(o, ctx, false)
              : name == "fire"       ? risingSmoke(o, ctx, true)
              : name == "sphere"     ? sphere(o)
              : name == "hybrid"     ? hybrid(o, ctx)
                                     : surfaces(o);
    s.origin = spec;
    return s;
  }
  std::string list;
  for (const BuiltinInfo& info : builtinScenes()) list += (list.empty() ? "" : ", ") + info.name;
  throw InputError(fmt::format("unknown builtin scene '{}' (builtins: {})", name, list), {.file = spec});
}

}  // namespace plume::scene::builtin
