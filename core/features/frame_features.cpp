#include "features/frame_features.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "features/feature_catalog.h"
#include "features/frame_stages.h"
#include "features/image_ops.h"
#include "util/error.h"
#include "util/memory_budget.h"

namespace plume::features {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// Every channel computed at the settings' reduced size, resized to the output size.
void resizeToOutput(FrameFeatures& f, int W, int H) {
  const auto t0 = Clock::now();
  const int lw = f.width, lh = f.height;
  for (auto& [name, values] : f.channels) {
    if (name == "object_id") {
      std::vector<float> nearest(std::size_t(W) * H);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          nearest[std::size_t(y) * W + x] =
              values[std::size_t(std::min(lh - 1, y * lh / H)) * lw + std::size_t(std::min(lw - 1, x * lw / W))];
      values = std::move(nearest);
      continue;
    }
    values = resizeBilinear(values, lw, lh, W, H);
    if (name == "mask")
      for (float& v : values) v = v >= 0.5f ? 1.0f : 0.0f;
    if (name == "intensity_l_gradient")  // per pixel of the output
      for (float& v : values) v *= float(double(lw) / W);
  }
  f.width = W;
  f.height = H;
  f.timings.screen += secondsSince(t0);
  f.timings.total += secondsSince(t0);
}

}  // namespace

namespace detail {

namespace {

/// The apparent normals and curvatures (eqs. 11, 12): T and the prefiltered T̃ as spline fields.
/// Both from one spline evaluation when they share the filter; either alone evaluates only what
/// it needs (the gradient of an evaluation does not depend on whether the Hessian is taken, so
/// the values are the same).
void geometryIntegrands(FrameWork& w) {
  const PreparedVolume& vol = *w.vol;
  const FeatureSettings& settings = w.settings;
  const bool normals = w.plan.normals, curvatures = w.plan.curvatures;
  const ViewFrame view(w.cam);
  std::shared_ptr<const scene::DenseGrid> tGrid, tFiltered;
  const bool sharedFilter = settings.normalFilterVoxels == settings.curvatureFilterVoxels;
  if (!vol.empty()) {
    const std::vector<float> tNodes = nodeTransmittance(*w.nodes);
    if (curvatures || sharedFilter)
      tFiltered = std::make_shared<const scene::DenseGrid>(
          splineGrid(gaussianFilter(tNodes, vol.dims, settings.curvatureFilterVoxels, w.ctx), vol.dims));
    if (normals && !sharedFilter)
      tGrid = std::make_shared<const scene::DenseGrid>(
          splineGrid(gaussianFilter(tNodes, vol.dims, settings.normalFilterVoxels, w.ctx), vol.dims));
  }
  if (normals && curvatures && sharedFilter) {
    w.normalAt = w.line.add(makeGeometryIntegrand(tFiltered, vol.worldToIndex, view));
    w.curvatureAt = w.normalAt + 3;
    return;
  }
  if (normals) w.normalAt = w.line.add(makeNormalIntegrand(sharedFilter ? tFiltered : tGrid, vol.worldToIndex, view));
  if (curvatures) w.curvatureAt = w.line.add(makeCurvatureIntegrand(tFiltered, vol.worldToIndex));
}

/// Apparent relative velocity (eq. 14) only where something can move on screen: the frame has
/// velocity (also when its medium is still vacuum, so a shot keeps one channel set), the camera
/// moves, or surfaces are seen while they move.
void velocityIntegrand(FrameWork& w) {
  const scene::Scene& scene = w.scene;
  const int frame = w.frame;
  bool animatedSurface = false;
  for (const scene::Surface& surf : scene.surfaces)
    animatedSurface = animatedSurface || (surf.source && surf.source->animated());
  // A medium moves on screen when it flows or when the camera moves (eq. 14 is relative to
  // the camera): a still medium under an orbiting camera has a velocity field too.
  const bool volumeMotion =
      scene.hasMedium() && ((w.volume.velocity && !w.volume.velocity->empty()) || scene.camera.animated());
  const bool surfaceMotion = w.surfaces && (animatedSurface || scene.camera.animated());
  if (!volumeMotion && !surfaceMotion) return;
  // Eq. (14) differences frame n → n+1; the last frame of a shot has no next frame, so it
  // uses n−1 → n (camera motion kept, unlike the released code's zero camera motion there).
  const bool lastFrame = scene.frameCount() > 1 && frame >= scene.frameEnd;
  const int fa = lastFrame ? frame - 1 : frame;
  const int fb = lastFrame || scene.frameCount() == 1 ? frame : frame + 1;
  MotionCameras cams{featureCamera(scene, fa, w.settings), featureCamera(scene, fb, w.settings),
                     1.0 / (scene.fps > 0.0 ? scene.fps : 24.0)};
  std::vector<glm::vec2> nodeVelocity;
  if (!w.vol->empty())
    nodeVelocity = nodeScreenVelocity(*w.vol, *w.nodes, w.volume.velocity ? &*w.volume.velocity : nullptr, cams,
                                      lastFrame, w.ctx);
  std::vector<glm::dvec3> posA, posB;
  if (w.surfaces) {
    const std::vector<glm::dvec3>& here = w.surfaces->mesh.positions;
    posA = lastFrame ? (animatedSurface ? mergedPositions(scene, fa) : here) : here;
    posB = lastFrame ? here : (animatedSurface ? mergedPositions(scene, fb) : here);
  }
  w.velocityAt = w.line.add(makeVelocityIntegrand(std::move(nodeVelocity), w.vol->dims, cams, std::move(posA),
                                                  std::move(posB), lastFrame));
}

}  // namespace

void buildIntegrands(FrameWork& w) {
  auto t = Clock::now();
  if (w.plan.geometry()) geometryIntegrands(w);
  w.out.timings.geometry = secondsSince(t);
  t = Clock::now();
  if (w.plan.velocity) velocityIntegrand(w);
  w.out.timings.velocity = secondsSince(t);
}

}  // namespace detail

const std::vector<float>& FrameFeatures::channel(const std::string& name) const {
  auto it = channels.find(name);
  if (it == channels.end()) throw InternalError(fmt::format("feature channel '{}' was not computed", name));
  return it->second;
}

constexpr double kFeatureBytesPerPixel = 768.0;

scene::Camera featureCamera(const scene::Scene& scene, int frame, const FeatureSettings& settings) {
  scene::Camera cam = scene.camera.at(frame);
  const int w = settings.width;
  const double h = settings.height > 0 ? settings.height : std::max(1.0, std::round(double(w) * cam.height / cam.width));
  if (h > scene::kMaxImageSide)
    throw InputError(fmt::format("the feature images would be {}×{:.0f} pixels (the camera's {}×{} at width {}), over {} "
                                 "pixels a side; set the height too",
                                 w, h, cam.width, cam.height, w, scene::kMaxImageSide),
                     {.frame = frame, .key = "height"});
  cam.width = w;
  cam.height = int(h);
  // Measured: a frame's features take about 750 bytes per pixel at their peak (builtin:rising-smoke,
  // 512² to 2048²: 0.38, 0.96, 3.3 GB).
  memory::require(std::uint64_t(kFeatureBytesPerPixel * double(w) * h),
                  fmt::format("computing {}×{:.0f} feature images", w, h), {.frame = frame, .key = "width"});
  return cam;
}


FrameFeatures computeFrameFeatures(const scene::Scene& scene, int frame, const FeatureSettings& settings,
                                   const RunContext& ctx, const FeatureRequest& request) {
  auto start = Clock::now();
  scene::VolumeFrame vf;
  vf.frame = frame;
  if (scene.hasMedium()) vf = scene.volume->load(frame, ctx);
  double load = secondsSince(start);
  FrameFeatures f = computeFrameFeatures(scene, vf, frame, settings, ctx, request);
  f.timings.load = load;
  f.timings.total += load;
  return f;
}

FrameFeatures computeFrameFeatures(const scene::Scene& scene, const scene::VolumeFrame& volume, int frame,
                                   const FeatureSettings& settings, const RunContext& ctx,
                                   const FeatureRequest& request) {
  settings.validate();
  if (settings.renderScale < 1.0) {
    // Compute at the reduced size, then resize every channel to the output size.
    const scene::Camera full = featureCamera(scene, frame, settings);
    FeatureSettings low = settings;
    low.renderScale = 1.0;
    low.width = std::max(8, int(std::lround(full.width * settings.renderScale)));
    low.height = std::max(8, int(std::lround(full.height * settings.renderScale)));
    FrameFeatures f = computeFrameFeatures(scene, volume, frame, low, ctx, request);
    resizeToOutput(f, full.width, full.height);
    return f;
  }
  const auto start = Clock::now();
  FrameFeatures out;
  out.frame = frame;
  out.plan = planFeatures(request, settings, featureCatalog(scene));
  detail::FrameWork work(scene, volume, frame, settings, out.plan, ctx, out);
  detail::prepareFrame(work);
  detail::computeLattice(work);
  detail::buildIntegrands(work);
  detail::marchPixels(work);
  detail::screenPasses(work);
  out.volume = work.vol;
  out.nodes = work.nodes;
  out.timings.total = secondsSince(start);
  ctx.report(1.0, "features");
  return out;
}

}  // namespace plume::features
