#include "paint/paint_settings.h"

#include <cmath>

#include "util/error.h"

namespace plume::paint {
namespace {

constexpr PaintStyle kStyles[] = {PaintStyle::Oil, PaintStyle::Pencil, PaintStyle::Charcoal, PaintStyle::Transparent};

void require(bool ok, const char* key, const std::string& what) {
  if (!ok) throw InputError(fmt::format("paint setting {} must be {}", key, what), {.key = key});
}

void inRange(double v, double lo, double hi, const char* key) {
  require(std::isfinite(v) && v >= lo && v <= hi, key, fmt::format("in [{}, {}] (is {})", lo, hi, v));
}

void positive(double v, const char* key) {
  require(std::isfinite(v) && v > 0.0, key, fmt::format("> 0 (is {})", v));
}

void nonNegative(double v, const char* key) {
  require(std::isfinite(v) && v >= 0.0, key, fmt::format(">= 0 (is {})", v));
}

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

void PaintSettings::validate() const {
  require(canvasWidth >= 1 && canvasWidth <= 16384, "canvas_width", fmt::format("in [1, 16384] (is {})", canvasWidth));
  require(canvasHeight >= 1 && canvasHeight <= 16384, "canvas_height",
          fmt::format("in [1, 16384] (is {})", canvasHeight));
  inRange(backgroundR, 0, 1, "background_r");
  inRange(backgroundG, 0, 1, "background_g");
  inRange(backgroundB, 0, 1, "background_b");
  inRange(backgroundA, 0, 1, "background_a");
  inRange(undercoatOpacity, 0, 1, "undercoat_opacity");
  inRange(paperOpacity, 0, 1, "paper_opacity");
  require(brushVariants >= 1 && brushVariants <= 256, "brush_variants", "in [1, 256]");
  require(brushLevels >= 1 && brushLevels <= 8, "brush_levels", "in [1, 8]");
  nonNegative(topFactor, "top_factor");
  nonNegative(additiveFactor, "additive_factor");
  nonNegative(additiveLogFactor, "additive_log_factor");
  positive(texStep, "tex_step");
  nonNegative(heightScale, "height_scale");
  positive(vz, "vz");
  require(std::isfinite(lx), "lx", "finite");
  require(std::isfinite(ly), "ly", "finite");
  positive(lz, "lz");
  nonNegative(glossiness, "glossiness");
  inRange(kd, 0, 1, "kd");
  inRange(ks, 0, 1, "ks");
  inRange(ka, 0, 1, "ka");
  nonNegative(lightIntensity, "light_intensity");
  positive(canvasScale, "canvas_scale");
  positive(pencilFactor, "pencil_factor");
  nonNegative(paperHeightScale, "paper_height_scale");
  positive(paperTexStep, "paper_tex_step");
  positive(paperRepeats, "paper_repeats");
  inRange(charcoalTooth, 0, 1, "charcoal_tooth");
  positive(charcoalSoftness, "charcoal_softness");
  inRange(charcoalSmudge, 0, 1, "charcoal_smudge");
  inRange(charcoalDarkening, 0, 1, "charcoal_darkening");
  require(std::isfinite(opacity) && opacity > 0.0 && opacity <= 1.0, "opacity", "in (0, 1]");
}

const std::vector<SettingsField<PaintSettings>>& paintSettingsFields() {
  using S = PaintSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"canvas_width", &S::canvasWidth},
      {"canvas_height", &S::canvasHeight},
      {"background_r", &S::backgroundR},
      {"background_g", &S::backgroundG},
      {"background_b", &S::backgroundB},
      {"background_a", &S::backgroundA},
      {"undercoat_opacity", &S::undercoatOpacity},
      {"paper_opacity", &S::paperOpacity},
      {"brush_variants", &S::brushVariants},
      {"brush_levels", &S::brushLevels},
      {"top_factor", &S::topFactor},
      {"additive_factor", &S::additiveFactor},
      {"additive_log_factor", &S::additiveLogFactor},
      {"tex_step", &S::texStep},
      {"height_scale", &S::heightScale},
      {"vz", &S::vz},
      {"lx", &S::lx},
      {"ly", &S::ly},
      {"lz", &S::lz},
      {"glossiness", &S::glossiness},
      {"kd", &S::kd},
      {"ks", &S::ks},
      {"ka", &S::ka},
      {"light_intensity", &S::lightIntensity},
      {"canvas_scale", &S::canvasScale},
      {"pencil_factor", &S::pencilFactor},
      {"paper_height_scale", &S::paperHeightScale},
      {"paper_tex_step", &S::paperTexStep},
      {"paper_repeats", &S::paperRepeats},
      {"charcoal_tooth", &S::charcoalTooth},
      {"charcoal_softness", &S::charcoalSoftness},
      {"charcoal_smudge", &S::charcoalSmudge},
      {"charcoal_darkening", &S::charcoalDarkening},
      {"opacity", &S::opacity},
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
