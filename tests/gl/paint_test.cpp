// GL tier: the painter (core/paint/painter.h) under the headless context — coverage against the
// CPU rasteriser, compositing, premultiplication, pigment mixing, bad input and golden images.
// Goldens: tests/data/golden/paint_<style>.png (sRGB straight, 128²), compared with a tolerance
// of mean |Δ| ≤ 1.5/255 and at most 0.5 % of samples off by more than 12/255 (llvmpipe vs other
// drivers differ in the last bits of filtering). Regenerate deliberately with
// PLUME_UPDATE_GOLDEN=1 test_gl -tc='*golden*', then look at the PNGs.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <glad/gl.h>

#include "gl_fixture.h"
#include "gpu/context.h"
#include "paint/brush_textures.h"
#include "paint/painter.h"
#include "paint/pigment.h"
#include "paint/transparent.h"
#include "paint_support.h"
#include "strokes/raster.h"
#include "support/test_support.h"

namespace plume {
namespace {

using paint::Painter;
using paint::PaintSettings;
using paint::PaintStyle;

PaintSettings smallCanvas(PaintStyle style, int size = 128) {
  PaintSettings s;
  s.style = style;
  s.canvasWidth = s.canvasHeight = size;
  return s;
}

/// An opaque white brush file (every texel alpha 1), so coverage is the ribbon itself.
std::string opaqueBrush(const test::TempDir& dir) {
  const std::string path = (dir / "opaque.png").string();
  writeImage(path, Image(64, 32, 4, 1.0f));
  return path;
}

Image solid(int w, int h, glm::vec4 rgba) {
  Image img(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c) img.at(x, y, c) = rgba[c];
  return img;
}

}  // namespace

TEST_SUITE("gl") {
  TEST_CASE("builtin brush textures: embedded PNGs match the generator, occupancy footprint is shrunk") {
    for (paint::BuiltinTexture t : paint::kAllBuiltinTextures) {
      CAPTURE(std::string(paint::builtinTextureFile(t)));
      const Image embedded = paint::loadBuiltinTexture(t);
      const Image fresh = paint::generateTexture(t);
      REQUIRE(embedded.width == fresh.width);
      REQUIRE(embedded.height == fresh.height);
      REQUIRE(embedded.channels == 4);
      CHECK(test::maxAbsDiff(embedded, fresh) <= 0.5f / 255.0f + 1e-6f);
    }
    auto extent = [](const Image& img) {  // (rows, columns) spanned by alpha > 8/255
      int r0 = img.height, r1 = -1, c0 = img.width, c1 = -1;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
          if (img.at(x, y, 3) > 8.0f / 255.0f) {
            r0 = std::min(r0, y), r1 = std::max(r1, y), c0 = std::min(c0, x), c1 = std::max(c1, x);
          }
      return glm::vec2(float(r1 - r0 + 1), float(c1 - c0 + 1));
    };
    // The look of the oil brush is a solid blob like the released texture.png (spec §6.3): alpha
    // > 8/255 over 77 % of the rows and ~98 % of the columns, 56–70 % of the texels above ½ (58 %
    // released), and no
    // holes inside its body (the bristles show in the relief).
    const Image oil = paint::loadBuiltinTexture(paint::BuiltinTexture::OilColor);
    const glm::vec2 full = extent(oil);
    CHECK(full.x / float(oil.height) == doctest::Approx(0.77).epsilon(0.06));
    CHECK(full.y / float(oil.width) > 0.93f);
    std::size_t above = 0, holes = 0;
    for (int y = 0; y < oil.height; ++y)
      for (int x = 0; x < oil.width; ++x) {
        above += oil.at(x, y, 3) > 0.5f ? 1 : 0;
        const float du = (x + 0.5f) / oil.width - 0.45f, dv = (y + 0.5f) / oil.height - 0.5f;
        if ((du / 0.35f) * (du / 0.35f) + (dv / 0.3f) * (dv / 0.3f) < 1.0f && oil.at(x, y, 3) < 0.5f) ++holes;
      }
    CHECK(double(above) / (oil.width * oil.height) > 0.56);
    CHECK(double(above) / (oil.width * oil.height) < 0.7);
    CHECK(holes == 0);
    // A different seed gives a different brush.
    CHECK(test::maxAbsDiff(paint::generateTexture(paint::BuiltinTexture::OilColor, 7),
                           paint::generateTexture(paint::BuiltinTexture::OilColor)) > 0.5f);
  }

  TEST_CASE("no strokes: the output is the undercoat over the background, linear premultiplied") {
    test::glContext();
    PaintSettings s = smallCanvas(PaintStyle::Oil, 32);
    s.backgroundR = s.backgroundG = s.backgroundB = 0.5;
    s.backgroundA = 1.0;
    Painter painter(s);
    const Image bg = painter.paint({}, nullptr, RunContext{});
    REQUIRE(bg.width == 32);
    REQUIRE(bg.channels == 4);
    CHECK(bg.at(5, 7, 0) == doctest::Approx(srgbToLinear(0.5f)).epsilon(1e-4));
    CHECK(bg.at(5, 7, 3) == doctest::Approx(1.0f));
    // A 2×2 half-transparent red undercoat, resized to the canvas, over the grey.
    const Image under = solid(2, 2, {1.0f, 0.0f, 0.0f, 0.5f});
    const Image out = painter.paint({}, &under, RunContext{});
    CHECK(out.at(16, 16, 0) == doctest::Approx(0.5f + 0.5f * srgbToLinear(0.5f)).epsilon(1e-4));
    CHECK(out.at(16, 16, 1) == doctest::Approx(0.5f * srgbToLinear(0.5f)).epsilon(1e-4));
    CHECK(out.at(16, 16, 3) == doctest::Approx(1.0f));
    gpu::checkGlError("painting nothing");
  }

  TEST_CASE("a stroke covers the CPU rasteriser's pixels within a one-pixel border") {
    test::glContext();
    const test::TempDir dir("plume-paint");
    const strokes::Stroke stroke = test::straightStroke({0.2f, 0.3f}, {0.8f, 0.55f}, 0.09f, {0.2f, 0.4f, 0.9f, 1.0f});
    for (bool builtin : {false, true}) {
      CAPTURE(builtin);
      PaintSettings s = smallCanvas(PaintStyle::Pencil, 96);
      s.paperOpacity = 0.0;
      s.paperHeightScale = 0.0;  // flat paper: pencil density 1, alpha = brush alpha
      if (!builtin) s.brushFile = opaqueBrush(dir);
      Painter painter(s);
      const Image gl = painter.paint({stroke}, nullptr, RunContext{});
      const Image brushImage =
          builtin ? paint::loadBuiltinTexture(paint::BuiltinTexture::PencilBrush) : paint::loadTextureFile(s.brushFile);
      const strokes::BrushAtlas atlas = strokes::BrushAtlas::fromImage(brushImage);
      Image cpu(96, 96, 1);
      strokes::rasterizeStroke(stroke, atlas, 96, 96,
                               [&](int x, int y, float a, float, float) { cpu.at(x, y, 0) = a; });
      auto near = [&](const Image& img, int c, int x, int y, float thr) {
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (img.at(std::clamp(x + dx, 0, 95), std::clamp(y + dy, 0, 95), c) > thr) return true;
        return false;
      };
      int cpuPixels = 0, missed = 0, stray = 0, disagree = 0;
      double alphaDiff = 0.0;
      for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
          const float g = gl.at(x, y, 3), c = cpu.at(x, y, 0);
          cpuPixels += c > 0.0f;
          alphaDiff += std::abs(g - c);
          const float edge = builtin ? 4.0f / 255.0f : 0.0f;  // 8-bit brush texels: faint-edge rounding
          disagree += (c > edge) != (g > edge);
          if (c > 0.0f && !near(gl, 3, x, y, 0.0f)) ++missed;
          if (g > 0.0f && !near(cpu, 0, x, y, 0.0f)) ++stray;
        }
      CHECK(cpuPixels > 300);
      CHECK(missed == 0);
      CHECK(stray == 0);
      CHECK(disagree <= cpuPixels / 50);
      CHECK(alphaDiff / cpuPixels < (builtin ? 0.03 : 0.01));
    }
    gpu::checkGlError("painting one stroke");
  }

  TEST_CASE("every style: premultiplied output (rgb ≤ a ≤ 1), no GL error, strokes change the image") {
    test::glContext();
    const std::vector<strokes::Stroke> strokes = test::scatteredStrokes(60, 0.12f, 3);
    const Image under = solid(8, 8, {0.7f, 0.65f, 0.6f, 1.0f});
    for (PaintStyle style : {PaintStyle::Oil, PaintStyle::Pencil, PaintStyle::Charcoal, PaintStyle::Transparent}) {
      CAPTURE(std::string(paint::paintStyleName(style)));
      Painter painter(smallCanvas(style, 64));
      for (const Image* u : {static_cast<const Image*>(nullptr), &under}) {
        const Image out = painter.paint(strokes, u, RunContext{});
        const Image ground = painter.paint({}, u, RunContext{});
        int bad = 0;
        for (std::size_t i = 0; i < out.pixels.size(); i += 4) {
          const float a = out.pixels[i + 3];
          bad += !(a >= 0.0f && a <= 1.0f + 1e-6f);
          for (int c = 0; c < 3; ++c) bad += !(out.pixels[i + c] >= 0.0f && out.pixels[i + c] <= a + 1e-5f);
        }
        CHECK(bad == 0);
        CHECK(test::meanAbsDiff(out, ground) > 0.01);
      }
      gpu::checkGlError("painting every style");
    }
  }

  TEST_CASE("the same strokes paint the same picture at twice the resolution") {
    test::glContext();
    const std::vector<strokes::Stroke> strokes = test::scatteredStrokes(40, 0.15f, 5);
    for (PaintStyle style : {PaintStyle::Oil, PaintStyle::Charcoal}) {
      CAPTURE(std::string(paint::paintStyleName(style)));
      const Image small = Painter(smallCanvas(style, 64)).paint(strokes, nullptr, RunContext{});
      const Image large = Painter(smallCanvas(style, 128)).paint(strokes, nullptr, RunContext{});
      Image down(64, 64, 4);
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
          for (int c = 0; c < 4; ++c)
            down.at(x, y, c) = 0.25f * (large.at(2 * x, 2 * y, c) + large.at(2 * x + 1, 2 * y, c) +
                                        large.at(2 * x, 2 * y + 1, c) + large.at(2 * x + 1, 2 * y + 1, c));
      CHECK(test::meanAbsDiff(small, down) < 0.05);  // bristle detail differs, not the layout
    }
  }

  TEST_CASE("transparent strokes mix with the undercoat as pigments") {
    test::glContext();
    const test::TempDir dir("plume-paint");
    PaintSettings s = smallCanvas(PaintStyle::Transparent, 48);
    s.brushFile = opaqueBrush(dir);
    s.opacity = 0.5;
    Painter painter(s);
    const glm::vec3 yellowSrgb(0.98f, 0.85f, 0.1f), blueSrgb(0.1f, 0.2f, 0.75f);
    const Image under = solid(4, 4, {yellowSrgb.r, yellowSrgb.g, yellowSrgb.b, 1.0f});
    const strokes::Stroke stroke = test::straightStroke({0.1f, 0.5f}, {0.9f, 0.5f}, 0.4f, {blueSrgb, 1.0f});
    const Image out = painter.paint({stroke}, &under, RunContext{});
    auto lin = [](glm::vec3 c) { return glm::vec3(srgbToLinear(c.r), srgbToLinear(c.g), srgbToLinear(c.b)); };
    const glm::vec3 expected = paint::PigmentModel::standard().mix(lin(yellowSrgb), lin(blueSrgb), 0.5f);
    const glm::vec3 got(out.at(24, 24, 0), out.at(24, 24, 1), out.at(24, 24, 2));
    CHECK(out.at(24, 24, 3) == doctest::Approx(1.0f));
    for (int c = 0; c < 3; ++c) CHECK(got[c] == doctest::Approx(expected[c]).epsilon(0.02));
    CHECK(got.g > got.r);  // blue over yellow paint is green, not the grey an RGB lerp gives
    CHECK(got.g > got.b);
    // Outside the stroke the undercoat is untouched.
    CHECK(out.at(24, 2, 0) == doctest::Approx(srgbToLinear(yellowSrgb.r)).epsilon(0.01));
    gpu::checkGlError("transparent painting");
  }

  TEST_CASE("corner colours: transparent as the CPU composite, oil from end to end") {
    test::glContext();
    const test::TempDir dir("plume-paint");
    const glm::vec3 blueSrgb(0.1f, 0.2f, 0.75f), yellowSrgb(0.98f, 0.85f, 0.1f);
    strokes::Stroke stroke = test::straightStroke({0.1f, 0.5f}, {0.9f, 0.5f}, 0.3f, {blueSrgb, 1.0f});
    stroke.corners = strokes::CornerColors{blueSrgb, yellowSrgb, blueSrgb, yellowSrgb};  // along, not across
    PaintSettings s = smallCanvas(PaintStyle::Transparent, 64);
    s.brushFile = opaqueBrush(dir);
    s.opacity = 0.5;
    s.backgroundR = s.backgroundG = s.backgroundB = s.backgroundA = 1.0;
    s.undercoatOpacity = 0.0;
    const Image gl = Painter(s).paint({stroke}, nullptr, RunContext{});
    const auto atlas = strokes::BrushAtlas::fromImage(readImage(s.brushFile), 1, 1);
    const Image cpu = paint::compositeTransparent({stroke}, atlas, 64, 64, glm::vec3(1.0f), 0.5, RunContext{});
    for (int x : {8, 20, 32, 44, 56}) {
      CAPTURE(x);
      REQUIRE(cpu.at(x, 32, 3) > 0.4f);
      for (int c = 0; c < 3; ++c) CHECK(gl.at(x, 32, c) == doctest::Approx(cpu.at(x, 32, c)).epsilon(0.03));
    }
    CHECK(gl.at(8, 32, 2) > gl.at(56, 32, 2));  // blue at the start, yellow at the end
    CHECK(gl.at(8, 32, 0) < gl.at(56, 32, 0));
    // Across: blue on the v = 0 side (above a stroke running along +x), yellow below.
    strokes::Stroke across = stroke;
    across.corners = strokes::CornerColors{blueSrgb, blueSrgb, yellowSrgb, yellowSrgb};
    const Image glAcross = Painter(s).paint({across}, nullptr, RunContext{});
    const Image cpuAcross = paint::compositeTransparent({across}, atlas, 64, 64, glm::vec3(1.0f), 0.5, RunContext{});
    for (int y : {25, 32, 39}) {
      CAPTURE(y);
      REQUIRE(cpuAcross.at(32, y, 3) > 0.4f);
      for (int c = 0; c < 3; ++c) CHECK(glAcross.at(32, y, c) == doctest::Approx(cpuAcross.at(32, y, c)).epsilon(0.03));
    }
    CHECK(glAcross.at(32, 25, 2) > glAcross.at(32, 39, 2));

    PaintSettings o = smallCanvas(PaintStyle::Oil, 64);
    o.brushFile = opaqueBrush(dir);
    const Image oil = Painter(o).paint({stroke}, nullptr, RunContext{});
    for (int c = 0; c < 3; ++c) {
      CAPTURE(c);
      const float start = srgbToLinear(blueSrgb[c]), end = srgbToLinear(yellowSrgb[c]);
      const float a = oil.at(8, 32, c), b = oil.at(32, 32, c), e = oil.at(56, 32, c);
      CHECK((b - a) * (end - start) > 0.0f);  // monotone from the start colour to the end colour
      CHECK((e - b) * (end - start) > 0.0f);
    }
    gpu::checkGlError("colour gradient painting");
  }

  TEST_CASE("the reused stroke buffers: a painter gives the same picture however many strokes it painted before") {
    test::glContext();
    for (PaintStyle style : {PaintStyle::Oil, PaintStyle::Transparent}) {
      CAPTURE(paint::paintStyleName(style));
      std::vector<strokes::Stroke> few, many;
      for (int i = 0; i < 300; ++i) {
        const float y = 0.05f + 0.9f * float(i) / 300.0f, x = 0.1f + 0.3f * float(i % 7) / 7.0f;
        const strokes::Stroke s = test::straightStroke({x, y}, {x + 0.4f, y + 0.02f}, 0.03f,
                                                       {0.2f + 0.002f * i, 0.5f, 0.8f - 0.002f * i, 1.0f}, 6, std::uint64_t(i));
        many.push_back(s);
        if (i % 10 == 0) few.push_back(s);
      }
      Painter painter(smallCanvas(style, 96));
      const Image first = painter.paint(few, nullptr, RunContext{});
      const Image grown = painter.paint(many, nullptr, RunContext{});  // the buffers grow
      const Image again = painter.paint(few, nullptr, RunContext{});   // and are reused, larger
      CHECK(again.pixels == first.pixels);
      CHECK(grown.pixels == Painter(smallCanvas(style, 96)).paint(many, nullptr, RunContext{}).pixels);
      CHECK(painter.paint({}, nullptr, RunContext{}).pixels.size() == first.pixels.size());  // no strokes
    }
    gpu::checkGlError("reused stroke buffers");
  }

  TEST_CASE("charcoal: overlapping strokes are darker than one") {
    test::glContext();
    Painter painter(smallCanvas(PaintStyle::Charcoal, 64));
    const strokes::Stroke a = test::straightStroke({0.2f, 0.5f}, {0.8f, 0.5f}, 0.3f, {0.5f, 0.4f, 0.3f, 1.0f});
    const Image once = painter.paint({a}, nullptr, RunContext{});
    const Image thrice = painter.paint({a, a, a}, nullptr, RunContext{});
    const Image u1 = paint::unpremultiply(once), u3 = paint::unpremultiply(thrice);
    CHECK(u3.at(32, 32, 0) < u1.at(32, 32, 0) * 0.8f);
    CHECK(thrice.at(32, 32, 3) >= once.at(32, 32, 3));
  }

  TEST_CASE("bad input is an InputError naming what is wrong") {
    test::glContext();
    PaintSettings s = smallCanvas(PaintStyle::Oil, 32);
    s.canvasWidth = 0;
    CHECK_THROWS_AS(Painter{s}, InputError);
    s.canvasWidth = 100000;
    CHECK_THROWS_WITH_AS(Painter{s}, doctest::Contains("canvas_width"), InputError);
    s = smallCanvas(PaintStyle::Oil, 32);
    s.kd = 2.0;
    CHECK_THROWS_WITH_AS(Painter{s}, doctest::Contains("kd"), InputError);
    s = smallCanvas(PaintStyle::Oil, 32);
    s.brushFile = "/nonexistent/brush.png";
    CHECK_THROWS_AS(Painter{s}, InputError);

    Painter painter(smallCanvas(PaintStyle::Oil, 32));
    std::vector<strokes::Stroke> strokes = test::scatteredStrokes(3, 0.2f, 1);
    strokes[1].color.g = std::nanf("");
    strokes[1].anchorId = 77;
    CHECK_THROWS_WITH_AS(painter.paint(strokes, nullptr, RunContext{}), doctest::Contains("stroke 1 (anchor 77)"),
                         InputError);
    strokes = test::scatteredStrokes(3, 0.2f, 1);
    strokes[2].points.resize(1);
    CHECK_THROWS_WITH_AS(painter.paint(strokes, nullptr, RunContext{}), doctest::Contains("stroke 2"), InputError);
    strokes = test::scatteredStrokes(3, 0.2f, 1);
    strokes[0].width = -1.0f;
    CHECK_THROWS_AS(painter.paint(strokes, nullptr, RunContext{}), InputError);
    Image nanUnder = solid(2, 2, {0.5f, 0.5f, 0.5f, 1.0f});
    nanUnder.at(1, 1, 2) = std::nanf("");
    CHECK_THROWS_WITH_AS(painter.paint({}, &nanUnder, RunContext{}), doctest::Contains("undercoat"), InputError);
    paint::PaintSettings t;
    CHECK_THROWS_WITH_AS(paint::applyPaintSetting(t, "no_such_key", "1"), doctest::Contains("no_such_key"), InputError);
    paint::applyPaintSetting(t, "style", "charcoal");
    paint::applyPaintSetting(t, "glossiness", "12.5");
    CHECK(t.style == PaintStyle::Charcoal);
    CHECK(t.glossiness == 12.5);
    gpu::checkGlError("bad input");
  }

  TEST_CASE("golden images of each style") {
    test::glContext();
    const std::filesystem::path goldenDir = std::filesystem::path(PLUME_SOURCE_DIR) / "tests/data/golden";
    const bool update = std::getenv("PLUME_UPDATE_GOLDEN") != nullptr;
    const std::vector<strokes::Stroke> strokes = test::scatteredStrokes(70, 0.16f, 11);
    Image under(4, 4, 4);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) {
        under.at(x, y, 0) = 0.3f + 0.15f * float(x);
        under.at(x, y, 1) = 0.5f;
        under.at(x, y, 2) = 0.8f - 0.15f * float(y);
        under.at(x, y, 3) = 1.0f;
      }
    for (PaintStyle style : {PaintStyle::Oil, PaintStyle::Pencil, PaintStyle::Charcoal, PaintStyle::Transparent}) {
      const std::string name = std::string(paint::paintStyleName(style));
      CAPTURE(name);
      PaintSettings s = smallCanvas(style, 128);
      if (style == PaintStyle::Pencil || style == PaintStyle::Charcoal) s.undercoatOpacity = 0.25;
      const Image out = test::toSrgbStraight(Painter(s).paint(strokes, &under, RunContext{}));
      const std::filesystem::path golden = goldenDir / ("paint_" + name + ".png");
      if (update) {
        std::filesystem::create_directories(goldenDir);
        writeImage(golden, out);
        MESSAGE("wrote " << golden.string());
        continue;
      }
      REQUIRE_MESSAGE(std::filesystem::exists(golden), "missing golden " << golden.string());
      const Image ref = readImage(golden);
      REQUIRE(ref.width == out.width);
      REQUIRE(ref.channels == 4);
      int far = 0;
      for (std::size_t i = 0; i < out.pixels.size(); ++i)
        far += std::abs(out.pixels[i] - ref.pixels[i]) > 12.0f / 255.0f;
      CHECK(test::meanAbsDiff(out, ref) <= 1.5 / 255.0);
      CHECK(far <= int(out.pixels.size() / 200));
    }
  }
}

}  // namespace plume
