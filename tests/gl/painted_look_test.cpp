// GL tier: the painted look (issue 16) — strokes packed by the solid footprints and painted with
// the builtin brushes leave no pinhole inside the medium in any style, and oil paint keeps the
// transferred colour, deep darks included (the relief is lit on the display-encoded colour, as the
// released renderer lights it).
#include <doctest/doctest.h>

#include <cmath>

#include "../core/strokes/strokes_test_support.h"
#include "gl_fixture.h"
#include "paint/painter.h"
#include "project/frame_render.h"
#include "project/paint_fidelity.h"
#include "support/test_support.h"

namespace plume {
namespace {

/// The swirl fields (a disc of radius 0.4) in one colour, or the swirl's own colours.
strokes::StrokeFields fieldsOf(const glm::vec4* color) {
  strokes::StrokeFields f = strokes::test::swirlFields(128, 0.5);
  if (color)
    for (std::size_t i = 0; i < f.color.size(); i += 4)
      for (int c = 0; c < 4; ++c) f.color[i + std::size_t(c)] = (*color)[c];
  return f;
}

/// Frame 0 of the fields' strokes painted in `style` on a 256² canvas, measured.
project::PaintFidelity paintAndMeasure(paint::PaintStyle style, const strokes::StrokeFields& fields) {
  test::glContext();
  paint::PaintSettings ps;
  ps.style = style;
  ps.canvasWidth = ps.canvasHeight = 256;
  ps.backgroundR = 0.05, ps.backgroundG = 0.05, ps.backgroundB = 0.3, ps.backgroundA = 1.0;
  const strokes::StrokeSettings ss;
  const strokes::StrokeBrushes brushes = project::strokeBrushes(ps, ss);
  strokes::StrokeState state;
  const strokes::FrameStrokes made = strokes::generateStrokes(state, 0, fields, brushes, {256, 256}, ss, RunContext{});
  Image undercoat(fields.width, fields.height, 4);
  undercoat.pixels = fields.color;
  paint::Painter painter(ps);
  const Image painted = painter.paint(made.strokes, &undercoat, RunContext{});
  return project::measurePaintFidelity(painted, painter.strokeLayer(), fields, made.strokes, ss, ps);
}

}  // namespace

TEST_SUITE("gl") {
  TEST_CASE("no pinholes: every mask pixel is painted, in every style") {
    const strokes::StrokeFields fields = fieldsOf(nullptr);
    for (paint::PaintStyle style : {paint::PaintStyle::Oil, paint::PaintStyle::Pencil, paint::PaintStyle::Charcoal,
                                    paint::PaintStyle::Transparent}) {
      const project::PaintFidelity f = paintAndMeasure(style, fields);
      CAPTURE(std::string(paint::paintStyleName(style)));
      MESSAGE(paint::paintStyleName(style), ": ", f.maskPixels, " mask pixels, ", f.voidPixels, " unpainted, ",
              f.strokesPerThousandMaskPixels, " strokes per 1000, footprints cover the mask ", f.footprintCover,
              " times, mean ΔE ", f.meanDeltaE);
      CHECK(f.maskPixels > 30000);  // π · 102²
      CHECK(f.voidFraction() <= 1e-5);
    }
  }

  TEST_CASE("oil keeps the transferred colour: mid tones and deep blue") {
    // One colour everywhere: the painting differs from it only by the relief's light.
    for (const glm::vec4 color : {glm::vec4(0.55f, 0.6f, 0.5f, 1.0f), glm::vec4(0.04f, 0.06f, 0.35f, 1.0f)}) {
      const strokes::StrokeFields fields = fieldsOf(&color);
      const project::PaintFidelity f = paintAndMeasure(paint::PaintStyle::Oil, fields);
      CAPTURE(color.r);
      MESSAGE("oil over (", color.r, ", ", color.g, ", ", color.b, "): mean ΔE ", f.meanDeltaE);
      // Measured 2.1 and 4.3 (the released model lifts darks by its specular, ks · I ≈ 0.03 of
      // white); lit in linear light the deep blue came out 23.5 off (purple-grey), the mid tone 1.8.
      CHECK(f.meanDeltaE < (color.r < 0.1f ? 6.0 : 3.0));
    }
  }
}

}  // namespace plume
