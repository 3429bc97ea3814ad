// The render stage end to end on a tiny shot: transfer → strokes → painting, and its claims
// about frame ranges: a slice rendered alone (replaying the stroke stage) or resumed from the
// saved anchor state gives exactly the frames of one render of the whole range.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "features/feature_io.h"
#include "gl/gl_fixture.h"
#include "learn/style.h"
#include "paint/painter.h"
#include "project/frame_render.h"
#include "project/new_project.h"
#include "project/project.h"
#include "project/render.h"
#include "project/train.h"
#include "strokes/stroke_io.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/image.h"

namespace {

using plume::test::TempDir;
namespace pp = plume::project;

/// A trained project for 6 frames of a coarse rising smoke: exemplars made from its own features.
void makeProject(const std::filesystem::path& dir) {
  pp::NewProjectOptions np;
  np.width = 48;
  np.select = false;
  pp::Project p = pp::createProject("builtin:rising-smoke?res=16&frames=6", dir, np, {}).project;
  plume::learn::ExemplarAnnotation e;
  e.frame = 3;
  e.width = e.height = 48;
  p.exemplars.push_back(e);
  pp::saveProject(dir, p);
  // The palette's colours (cream to teal on blue), which the colour-optimisation figures below
  // were measured with; in the render's own, dark colours the optimiser gains less (29 % here).
  pp::exemplarsFromRender(dir, {.colors = plume::learn::ExemplarColors::Palette}, {});
  pp::trainProject(dir, {}, {});
}

pp::RenderSettings smallSettings(const std::filesystem::path& project) {
  pp::RenderSettings s = pp::renderSettingsFor(project, {"paint.canvas_width=96", "strokes.width_factor=0.6"});
  s.writeExr = false;
  s.gif = false;
  return s;
}

double maxDifference(const std::filesystem::path& a, const std::filesystem::path& b) {
  const plume::Image x = plume::readImage(a), y = plume::readImage(b);
  REQUIRE(x.pixels.size() == y.pixels.size());
  double m = 0.0;
  for (std::size_t i = 0; i < x.pixels.size(); ++i) m = std::max(m, double(std::abs(x.pixels[i] - y.pixels[i])));
  return m;
}

/// smallSettings without the orientation's space–time smoothing (it needs the frames ahead),
/// with strong controlled fluctuations (every frame of the 6 within reach of exemplar 3): what a
/// frame painted from its own features alone (previews, the app's timeline) can match.
pp::RenderSettings steadySettings(const std::filesystem::path& project) {
  pp::RenderSettings s = smallSettings(project);
  s.relocation.rMax = 0.08;
  s.relocation.sigmaFrames = 20.0;
  s.smoothing.enabled = false;
  return s;
}

/// The largest difference between a render's PNG (8-bit sRGB, straight alpha) and a painted
/// frame (linear premultiplied), in [0, 1].
double pngDifference(const std::filesystem::path& png, const plume::Image& painted) {
  const plume::Image a = plume::readImage(png);
  const plume::Image straight = plume::paint::unpremultiply(painted);
  REQUIRE(a.pixels.size() == straight.pixels.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const float v = i % 4 == 3 ? straight.pixels[i] : plume::linearToSrgb(std::clamp(straight.pixels[i], 0.0f, 1.0f));
    worst = std::max(worst, double(std::abs(std::clamp(v, 0.0f, 1.0f) - a.pixels[i])));
  }
  return worst;
}

}  // namespace

TEST_CASE("render: a slice replayed or resumed equals one render of the whole shot") {
  plume::test::glContext();
  TempDir dir;
  const std::filesystem::path project = dir / "project";
  makeProject(project);
  const pp::RenderSettings settings = smallSettings(project);
  auto& gl = plume::test::glContext();

  const plume::json::Json full = pp::renderProject(project, {1, 2, 3, 4, 5, 6}, dir / "full", {}, settings, gl, {});
  CHECK(full["mean_strokes"].get<double>() > 20);
  CHECK(full["per_frame"].size() == 6);
  for (const auto& f : full["per_frame"]) {
    CHECK(f["void_ratio"].get<double>() >= 0.0);
    CHECK(f["void_ratio"].get<double>() < 0.2);
  }
  CHECK(std::filesystem::exists(dir / "full" / "strokes" / "state_0007.bin"));

  // A slice with no saved state replays frames 1–3 without painting them.
  const plume::json::Json slice = pp::renderProject(project, {4, 5, 6}, dir / "slice", {}, settings, gl, {});
  CHECK(slice["replayed_frames"].size() == 3);
  CHECK_FALSE(std::filesystem::exists(dir / "slice" / "frames" / "frame_0003.png"));
  for (int f : {4, 5, 6}) {
    const std::string name = "frame_000" + std::to_string(f) + ".png";
    CHECK(maxDifference(dir / "full" / "frames" / name, dir / "slice" / "frames" / name) == 0.0);
  }

  // A render resuming from the saved state of frame 5 replays nothing.
  const plume::json::Json resumed = pp::renderProject(project, {5, 6}, dir / "full", {}, settings, gl, {});
  CHECK(resumed["replayed_frames"].empty());

  // --no-replay starts fresh strokes: frame 4 is then a first frame, all its strokes inserted.
  pp::RenderSettings fresh = settings;
  fresh.replay = false;
  const plume::json::Json cold = pp::renderProject(project, {4}, dir / "cold", {}, fresh, gl, {});
  CHECK(cold["per_frame"][0]["inserted"] == cold["per_frame"][0]["strokes"].get<int>() +
                                                 cold["per_frame"][0]["deleted_hidden"].get<int>());
}

TEST_CASE("render: the transparent style optimises corner colours inside the medium and reports it") {
  plume::test::glContext();
  TempDir dir;
  const std::filesystem::path project = dir / "project";
  makeProject(project);
  auto& gl = plume::test::glContext();
  pp::RenderSettings s = pp::renderSettingsFor(project, {"paint.style=transparent", "paint.canvas_width=128"});
  s.writeExr = false;
  s.gif = false;
  REQUIRE(s.strokes.colorGradient);
  const plume::json::Json r = pp::renderProject(project, {3, 4}, dir / "out", {}, s, gl, {});
  REQUIRE(r["color_optimization"].size() == 2);
  for (const auto& c : r["color_optimization"]) {
    const double before = c["mean_delta_e_before"].get<double>(), after = c["mean_delta_e_after"].get<double>();
    MESSAGE("mean ΔE " << before << " → " << after << " over " << c["pixels"] << " px, "
                       << c["pixels_outside_mask"] << " outside the mask, " << c["color_nodes"] << " nodes");
    // This shot is tiny (≈ 350 covered pixels, strokes of a few pixels, 44–49 % here); the
    // real-frame figures (36–41 %) are bench_color_frame's, docs/pigments.md.
    CHECK(after < 0.6 * before);
    CHECK(c["pixels"].get<int>() > 0);
    CHECK(c["pixels_outside_mask"].get<int>() > 0);  // strokes overhang the medium's rim
    CHECK(c["color_nodes"].get<int>() > 3 * r["per_frame"][0]["strokes"].get<int>());  // corners
  }
  const plume::strokes::FrameStrokes f = plume::strokes::loadFrameStrokes(dir / "out" / "strokes" / "strokes_0003.bin");
  REQUIRE_FALSE(f.strokes.empty());
  CHECK(f.strokes.front().corners.has_value());
}

TEST_CASE("render settings: project style object, overrides and style defaults; bad keys are named") {
  plume::test::glContext();
  TempDir dir;
  const std::filesystem::path project = dir / "project";
  makeProject(project);
  pp::Project p = pp::loadProject(project);
  p.style = {{"strokes", {{"width_factor", 0.5}}}, {"paint", {{"style", "pencil"}, {"glossiness", 12.0}}}};
  pp::saveProject(project, p);
  pp::RenderSettings s = pp::renderSettingsFor(project, {"paint.glossiness=20"});
  CHECK(s.strokes.widthFactor == doctest::Approx(0.5));
  CHECK(s.paint.style == plume::paint::PaintStyle::Pencil);
  CHECK(s.paint.glossiness == doctest::Approx(20.0));
  CHECK(s.paint.undercoatOpacity == doctest::Approx(0.0));  // pencil draws on paper
  CHECK(s.paint.backgroundA == doctest::Approx(1.0));
  s = pp::renderSettingsFor(project, {"paint.style=oil"});
  CHECK(s.paint.undercoatOpacity == doctest::Approx(1.0));
  CHECK_FALSE(s.strokes.colorGradient);  // oil keeps one colour per stroke (the released behaviour)
  s = pp::renderSettingsFor(project, {"paint.style=transparent"});
  CHECK(s.strokes.colorGradient);  // washes follow the field across each stroke
  s = pp::renderSettingsFor(project, {"paint.style=transparent", "strokes.color_gradient=false"});
  CHECK_FALSE(s.strokes.colorGradient);
  CHECK_THROWS_AS(pp::renderSettingsFor(project, {"strokes.nope=1"}), plume::InputError);
  CHECK_THROWS_AS(pp::renderSettingsFor(project, {"nogroup"}), plume::InputError);
  p.style = {{"strokes", {{"width_factor", "wide"}}}};
  pp::saveProject(project, p);
  try {
    pp::renderSettingsFor(project, {});
    FAIL("a malformed style value must be an error");
  } catch (const plume::InputError& e) {
    CHECK(std::string(e.what()).find("/style/strokes/width_factor") != std::string::npos);
  }
}

TEST_CASE("previewFrame: one frame alone equals a render's first frame without orientation smoothing") {
  auto& gl = plume::test::glContext();
  TempDir dir;
  const std::filesystem::path project = dir / "project";
  makeProject(project);
  const pp::RenderSettings settings = steadySettings(project);
  const plume::json::Json rendered = pp::renderProject(project, {1}, dir / "out", {}, settings, gl, {});

  const plume::learn::Style style = plume::learn::loadStyle(project / "style.json");
  const plume::learn::FeatureStack stack = pp::exemplarStack(project, 1);
  const plume::features::FrameFeatures raw = plume::features::readFeatureFrame(pp::featureFolder(project), 1);
  plume::paint::PaintSettings ps = settings.paint;
  ps.canvasHeight = pp::renderCanvas(ps, raw.width, raw.height).height;
  gl.makeCurrent();
  plume::paint::Painter painter(ps);
  const pp::FramePreview a = pp::previewFrame(style, stack, raw, settings, painter, {});
  CHECK(a.painted.width == 96);
  CHECK(a.painted.height == 96);
  CHECK(a.strokes.stats.strokes == rendered["per_frame"][0]["strokes"].get<int>());
  CHECK(a.strokes.stats.strokes > 20);
  // The same pixels as the render's PNG (sRGB, straight alpha, 8 bits).
  CHECK(pngDifference(dir / "out" / "frames" / "frame_0001.png", a.painted) <= 0.5 / 255.0 + 1e-6);
  // Repeatable, and a cancelled preview throws instead of returning a partial picture.
  const pp::FramePreview b = pp::previewFrame(style, stack, raw, settings, painter, {});
  CHECK(b.painted.pixels == a.painted.pixels);
  // The fluctuations are in it: without them the colours differ.
  pp::RenderSettings still = settings;
  still.relocation.enabled = false;
  const pp::FramePreview c = pp::previewFrame(style, stack, raw, still, painter, {});
  CHECK(c.attributes.color != a.attributes.color);
  // A relocation cache gives the same frame, and is reused while the frame and settings stay.
  pp::RelocationCache cache;
  const pp::FramePreview d = pp::previewFrame(style, stack, raw, settings, painter, {}, &cache);
  const std::uint64_t key = cache.key;
  CHECK(key != 0);
  CHECK(d.painted.pixels == a.painted.pixels);
  CHECK(pp::previewFrame(style, stack, raw, settings, painter, {}, &cache).painted.pixels == a.painted.pixels);
  CHECK(cache.key == key);
  pp::RenderSettings moved = settings;
  moved.relocation.seed = 9;
  pp::previewFrame(style, stack, raw, moved, painter, {}, &cache);
  CHECK(cache.key != key);
  plume::RunContext cancelled;
  cancelled.cancel.cancel();
  CHECK_THROWS_AS(pp::previewFrame(style, stack, raw, settings, painter, cancelled), plume::Cancelled);
  // A painter of another canvas is refused, naming the setting.
  plume::paint::PaintSettings other = ps;
  other.canvasWidth = 64;
  other.canvasHeight = 64;
  plume::paint::Painter small(other);
  CHECK_THROWS_AS(pp::previewFrame(style, stack, raw, settings, small, {}), plume::InputError);
}

TEST_CASE("ShotPainter: a shot painted frame by frame in memory equals render without orientation smoothing") {
  auto& gl = plume::test::glContext();
  TempDir dir;
  const std::filesystem::path project = dir / "project";
  makeProject(project);
  const pp::RenderSettings settings = steadySettings(project);
  pp::renderProject(project, {1, 2, 3, 4}, dir / "out", {}, settings, gl, {});

  auto style = std::make_shared<const plume::learn::Style>(plume::learn::loadStyle(project / "style.json"));
  pp::ShotPainter shot(style, settings);
  std::optional<plume::paint::Painter> painter;
  for (int f = 1; f <= 4; ++f) {
    const plume::features::FrameFeatures raw = plume::features::readFeatureFrame(pp::featureFolder(project), f);
    if (!painter) {
      plume::paint::PaintSettings ps = settings.paint;
      ps.canvasHeight = pp::renderCanvas(ps, raw.width, raw.height).height;
      gl.makeCurrent();
      painter.emplace(ps);
    }
    const pp::FramePreview p = shot.paintNext(f, pp::exemplarStack(project, f), raw, *painter, {});
    // Strokes carried over: after the first frame only some of a frame's strokes are new.
    if (f > 1) CHECK(p.strokes.stats.inserted < p.strokes.stats.strokes);
    CHECK_MESSAGE(pngDifference(dir / "out" / "frames" / fmt::format("frame_{:04d}.png", f), p.painted) <=
                      0.5 / 255.0 + 1e-6,
                  "frame " << f);
  }
  CHECK(shot.lastFrame() == 4);
  CHECK_THROWS_AS(shot.paintNext(6, pp::exemplarStack(project, 5), plume::features::readFeatureFrame(
                                                                       pp::featureFolder(project), 5),
                                 *painter, {}),
                  plume::InputError);
  shot.restart();
  CHECK_FALSE(shot.lastFrame());
}
