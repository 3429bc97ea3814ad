#include "paint/paint_settings.h"

#include <cmath>

#include "util/error.h"

namespace plume::paint {
namespace {

constexpr PaintStyle kStyles[] = {PaintStyle::Oil, PaintStyle::Pencil, PaintStyle::Charcoal, PaintStyle::Transparent};

}  // namespace

std::string_view paintStyleName(PaintStyle style) {
  switch (style) {
    case PaintStyle::Oil: return "oil";
    case PaintStyle::Pencil: return "pencil";
    case PaintStyle::Charcoal: return "charcoal";
    case PaintStyle::Transparent: return "transparent";
  }
  throw InternalError("unknown paint style");
}

PaintStyle parsePaintStyle(std::string_view name) {
  for (PaintStyle s : kStyles)
    if (paintStyleName(s) == name) return s;
  throw InputError(fmt::format("unknown paint style '{}' (oil, pencil, charcoal, transparent)", name),
                   {.key = "style"});
}

void PaintSettings::validate() const { validateRanges(*this, paintSettingsFields(), "paint setting"); }

const std::vector<SettingsField<PaintSettings>>& paintSettingsFields() {
  using S = PaintSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"canvas_width", &S::canvasWidth, rangeClosed(1, 16384)},
      {"canvas_height", &S::canvasHeight, rangeClosed(1, 16384)},
      {"background_r", &S::backgroundR, rangeClosed(0, 1)},
      {"background_g", &S::backgroundG, rangeClosed(0, 1)},
      {"background_b", &S::backgroundB, rangeClosed(0, 1)},
      {"background_a", &S::backgroundA, rangeClosed(0, 1)},
      {"undercoat_opacity", &S::undercoatOpacity, rangeClosed(0, 1)},
      {"paper_opacity", &S::paperOpacity, rangeClosed(0, 1)},
      {"brush_variants", &S::brushVariants, rangeClosed(1, 256)},
      {"brush_levels", &S::brushLevels, rangeClosed(1, 8)},
      {"top_factor", &S::topFactor, rangeAtLeast(0)},
      {"additive_factor", &S::additiveFactor, rangeAtLeast(0)},
      {"additive_log_factor", &S::additiveLogFactor, rangeAtLeast(0)},
      {"tex_step", &S::texStep, rangeAbove(0)},
      {"height_scale", &S::heightScale, rangeAtLeast(0)},
      {"vz", &S::vz, rangeAbove(0)},
      {"lx", &S::lx},
      {"ly", &S::ly},
      {"lz", &S::lz, rangeAbove(0)},
      {"relief_neutral", &S::reliefNeutral},
      {"glossiness", &S::glossiness, rangeAtLeast(0)},
      {"kd", &S::kd, rangeClosed(0, 1)},
      {"ks", &S::ks, rangeClosed(0, 1)},
      {"ka", &S::ka, rangeClosed(0, 1)},
      {"light_intensity", &S::lightIntensity, rangeAtLeast(0)},
      {"canvas_scale", &S::canvasScale, rangeAbove(0)},
      {"pencil_factor", &S::pencilFactor, rangeAbove(0)},
      {"paper_height_scale", &S::paperHeightScale, rangeAtLeast(0)},
      {"paper_tex_step", &S::paperTexStep, rangeAbove(0)},
      {"paper_repeats", &S::paperRepeats, rangeAbove(0)},
      {"charcoal_tooth", &S::charcoalTooth, rangeClosed(0, 1)},
      {"charcoal_softness", &S::charcoalSoftness, rangeAbove(0)},
      {"charcoal_smudge", &S::charcoalSmudge, rangeClosed(0, 1)},
      {"charcoal_darkening", &S::charcoalDarkening, rangeClosed(0, 1)},
      {"opacity", &S::opacity, rangeOpenClosed(0, 1)},
      {"optimize_colors", &S::optimizeColors},
  };
  return fields;
}

void applyPaintSetting(PaintSettings& settings, std::string_view key, const std::string& value) {
  if (key == "style") {
    settings.style = parsePaintStyle(value);
  } else if (key == "brush_file") {
    settings.brushFile = value;
  } else if (key == "height_brush_file") {
    settings.heightBrushFile = value;
  } else if (key == "paper_file") {
    settings.paperFile = value;
  } else if (!setFromText(settings, paintSettingsFields(), key, value)) {
    throw InputError(fmt::format("unknown paint setting '{}' (style, brush_file, height_brush_file, paper_file, {})",
                                 key, settingsKeys(paintSettingsFields())),
                     {.key = std::string(key)});
  }
}

}  // namespace plume::paint
