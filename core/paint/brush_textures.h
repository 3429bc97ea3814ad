#pragma once
/// The brush and paper textures of the painter (paper §9, Fig. 9; spec strokes.md §6.2–6.3, §13),
/// made by Plume itself: procedural, deterministic from a seed, written once into
/// resources/embed/ by bench/make_brushes and embedded into the binary, so the painter needs no
/// files at run time. Users may replace any of them with their own image files.
///
/// Conventions: every texture is an Image with 4 channels, straight alpha, row 0 = top. Brush
/// tiles are addressed by stroke coordinates u along ∈ [0, 1] (column 0 = stroke start) and
/// v across ∈ [0, 1] (row 0 = v = 0, the ribbon's −B side). Paper textures tile seamlessly in
/// both directions (their value is a height in R = G = B ∈ [0, 1], alpha 1).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "util/image.h"

namespace plume::paint {

/// Seed the committed textures were generated with.
inline constexpr std::uint64_t kBrushSeed = 20250811;

enum class BuiltinTexture {
  OilColor,       ///< oil brush: white RGB, a solid blob with a ragged rim and a dry streaky tail (texture.png, §6.3)
  OilHeight,      ///< bristle-streak height in RGB, the same alpha as OilColor (height.png)
  PencilBrush,    ///< graphite line: white RGB, fine streaky alpha tapering at both ends
  CharcoalBrush,  ///< soft charcoal stick pressure: white RGB, soft-edged mottled alpha
  PencilPaper,    ///< fine drawing-paper height field, tileable
  CharcoalPaper,  ///< coarse laid charcoal-paper tooth, tileable
};

inline constexpr BuiltinTexture kAllBuiltinTextures[] = {
    BuiltinTexture::OilColor,      BuiltinTexture::OilHeight,
    BuiltinTexture::PencilBrush,   BuiltinTexture::CharcoalBrush, BuiltinTexture::PencilPaper,
    BuiltinTexture::CharcoalPaper,
};

/// File name in resources/embed/ ("brush_oil.png", "paper_pencil.png", ...).
std::string_view builtinTextureFile(BuiltinTexture texture);

/// Generates `texture` procedurally (pure function of `seed`; a few ms to ~0.2 s).
/// Sizes: oil brushes 256 × 128, pencil brush 256 × 64, charcoal brush 256 × 128, papers 512².
Image generateTexture(BuiltinTexture texture, std::uint64_t seed = kBrushSeed);

/// Decodes the embedded PNG of `texture`. Throws InternalError when it was not embedded.
Image loadBuiltinTexture(BuiltinTexture texture);

/// Decodes an image file held in memory (any format OpenImageIO reads; `name` gives the format
/// by its extension and names the image in messages; decoded through a short-lived file in the
/// system temp folder). 8-bit alpha stays straight. Throws
/// InputError naming `name` when it cannot be decoded.
Image decodeImage(std::span<const std::byte> bytes, std::string_view name);

/// Reads a user texture file and returns it with 4 channels (grey → RGB, missing alpha → 1).
/// Throws InputError naming the file.
Image loadTextureFile(const std::string& path);

/// `image` with 4 channels: 1 channel → (v, v, v, 1), 2 → (v, v, v, a), 3 → (r, g, b, 1).
Image toRgba(const Image& image);

}  // namespace plume::paint
