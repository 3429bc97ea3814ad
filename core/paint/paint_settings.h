#pragma once
/// Settings of the painter (paper §9; spec strokes.md §12–14): the style, the canvas, the
/// compositing, and each style's parameters, with the released RisingSmoke values as defaults
/// where the official code has them. Every numeric setting is settable by its snake_case key
/// (paintSettingsFields(), util/settings_table.h); file paths and the style live beside the
/// table (the table holds numbers and booleans only).
#include <string>
#include <string_view>
#include <vector>

#include "util/settings_table.h"

namespace plume::paint {

/// One painter, four looks (docs/painting.md).
enum class PaintStyle {
  Oil,          ///< brush colour + height-map relief, Blinn–Phong lit (spec §12)
  Pencil,       ///< graphite deposited by stroke direction against the paper grain (spec §13)
  Charcoal,     ///< soft stick thresholded by paper tooth, smudged edges, darker overlaps (ours)
  Transparent,  ///< translucent strokes mixed as pigments (paper §9, Fig. 10; ours)
};

/// "oil", "pencil", "charcoal", "transparent".
std::string_view paintStyleName(PaintStyle style);
/// Inverse of paintStyleName. Throws InputError (key "style") listing the styles.
PaintStyle parsePaintStyle(std::string_view name);

struct PaintSettings {
  PaintStyle style = PaintStyle::Oil;

  // --- canvas and compositing -----------------------------------------------------------------
  int canvasWidth = 1024;   ///< output pixels, 1…16384; strokes are in canvas units (stroke.h)
  int canvasHeight = 1024;  ///< output pixels, 1…16384
  /// Background under everything, sRGB-encoded straight RGBA in [0,1] (spec §14 starts from 0).
  double backgroundR = 0.0, backgroundG = 0.0, backgroundB = 0.0, backgroundA = 0.0;
  double undercoatOpacity = 1.0;  ///< [0,1], multiplies the undercoat's alpha (spec §14: 1)
  /// [0,1] opacity of the lit paper ground of pencil and charcoal (white paper, spec §13.1);
  /// ignored by oil and transparent.
  double paperOpacity = 1.0;

  // --- brush atlas layout (spec §6.2), for user brush files --------------------------------------
  int brushVariants = 1;  ///< vertical tiles, ≥ 1; a stroke's texId picks one (clamped)
  int brushLevels = 1;    ///< horizontal length levels, 1…8; a stroke's mipLevel picks one (clamped)

  // --- lighting (oil strokes; the paper ground of pencil and charcoal), spec §12 ----------------
  double topFactor = 1.0;                      ///< combine_height_top_factor: weight of the topmost stroke's height
  double additiveFactor = 0.25;                ///< combine_height_additive_factor: weight of ln(1 + k·overlaps)
  double additiveLogFactor = 1.0;              ///< combine_height_additive_log_factor k
  double texStep = 0.0040356030768911415;      ///< finite-difference step, canvas fraction (> 0)
  double heightScale = 0.0007932152308166359;  ///< oil height → relief (≥ 0)
  double vz = 3.2;                             ///< viewer height above the canvas centre (> 0)
  double lx = 0.0, ly = 1.2, lz = 3.2;         ///< point light position (lz > 0), canvas-centred units
  double glossiness = 38.05462768008707;       ///< Blinn–Phong exponent g (≥ 0)
  double kd = 0.24, ks = 0.012, ka = 0.29;     ///< diffuse, specular, ambient weights, [0, 1]
  double lightIntensity = 2.8878583910449924;  ///< I (≥ 0)
  double canvasScale = 0.4;                    ///< canvas half-extent in light units (positions = scale·NDC)
  /// Oil: the relief shades and highlights the colour around what a flat canvas shows, and a flat
  /// canvas shows the transferred colour (true, default): the light of a flat canvas at the pixel
  /// is subtracted. False: the released formula, under which a flat canvas is ka + I·kd·(n·l) ≈
  /// 0.91–0.96 of the colour plus I·ks·spec ≈ 0.03 of white (darks lifted, lights dimmed).
  bool reliefNeutral = true;

  // --- pencil (spec §13) ----------------------------------------------------------------------
  double pencilFactor = 0.5;          ///< f in density (f + tan θ)/f, > 0; smaller = grain matters more
  double paperHeightScale = 0.00075;  ///< paper height → relief, ≥ 0 (also the charcoal paper's)
  double paperTexStep = 1.0;          ///< paper finite-difference step in paper texels, > 0
  double paperRepeats = 2.0;          ///< paper tiles across the canvas's longer side, > 0

  // --- charcoal (our design, docs/painting.md) ------------------------------------------------
  double charcoalTooth = 0.6;      ///< how deep full pressure reaches into the paper valleys, [0, 1]
  double charcoalSoftness = 0.12;  ///< width of the tooth threshold, > 0
  double charcoalSmudge = 0.22;    ///< opacity of the smudged halo around the grain, [0, 1]
  /// [0, 1]: how much darker many overlapping layers get (saturating: 1 − d·(1 − e^(−0.7·(layers − 1))))
  double charcoalDarkening = 0.35;

  // --- transparent (paper Fig. 10) --------------------------------------------------------------
  double opacity = 0.35;        ///< stroke opacity (0, 1], multiplies the stroke alpha
  bool optimizeColors = false;  ///< solve stroke colours so the mixture matches (the caller runs it)

  // --- user textures (empty = the builtin ones, brush_textures.h) ---------------------------------
  std::string brushFile;        ///< colour/alpha atlas of the style's brush (oil, pencil, charcoal)
  std::string heightBrushFile;  ///< oil height atlas (same layout); empty with a brushFile: brushFile's RGB
  std::string paperFile;        ///< paper height (pencil, charcoal), tileable

  /// Throws InputError naming the key of the first setting out of range.
  void validate() const;
};

/// The settings table (snake_case keys: canvas_width, top_factor, pencil_factor, ...).
const std::vector<SettingsField<PaintSettings>>& paintSettingsFields();

/// Applies `key=value`: "style" takes a style name, the file keys (brush_file,
/// height_brush_file, paper_file) take paths, the rest go through the table. Throws InputError
/// naming the key when it is unknown (listing the keys) or malformed.
void applyPaintSetting(PaintSettings& settings, std::string_view key, const std::string& value);

}  // namespace plume::paint
