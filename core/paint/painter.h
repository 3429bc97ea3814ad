#pragma once
/// The painter: turns a frame's strokes into the final image through OpenGL (paper §9, Fig. 9–10;
/// spec strokes.md §6, §12–14). One pipeline, four styles (PaintSettings::style):
///
/// - oil: colour pass (colour × brush, "over") and height pass (overlap count in RGB, additive;
///   topmost stroke's brush height in A, replace) in one draw with two targets; combined height
///   H = top·A + additive·ln(1 + k·256·count); Blinn–Phong shading of the relief (spec §12).
///   Deviation (docs/deviations.md): the diffuse and specular dot products are clamped at 0, and
///   the lit colour is clamped to [0, 1] with the colour buffer's alpha kept as coverage (the
///   released shader adds light to alpha, which breaks premultiplication at soft edges).
/// - pencil: strokes over a lit paper ground; graphite density (f + tan θ)/f with θ the angle
///   between the stroke tangent and the paper normal (spec §13), the resulting alpha clamped to
///   [0, 1] (the released code does not clamp).
/// - charcoal (ours): a soft stick pressure thresholded against the paper tooth (grainy edges,
///   solid centre), a faint smudge halo, and overlapping strokes darkening the colour.
/// - transparent (ours, paper Fig. 10): strokes with opacity < 1 "over"-blended in the pigment
///   latent space of paint/pigment.h (linear mixing there = Kubelka–Munk-like mixing), over the
///   undercoat's latents, then decoded in one full-screen pass.
///
/// Colour spaces: stroke colours and the undercoat arrive sRGB-encoded straight RGBA (as
/// transferred); they are decoded to linear on the CPU (stroke colours per vertex in
/// paint/stroke_batch.h, the undercoat before upload), so all blending, lighting and mixing is in
/// linear premultiplied RGBA. The output is linear premultiplied RGBA float (write it as EXR);
/// for PNG, unpremultiply() and write with sRGB encoding (straight alpha).
///
/// Resolution: strokes are in canvas units (strokes/stroke.h), so the same strokes paint at any
/// canvas size; brush textures map to stroke coordinates, paper textures repeat a fixed number of
/// times across the canvas, finite-difference steps are fractions of the canvas; the undercoat
/// (any size) is resampled bilinearly.
#include <memory>
#include <vector>

#include "paint/paint_settings.h"
#include "strokes/stroke.h"
#include "util/image.h"
#include "util/run_context.h"

namespace plume::paint {

/// Wall-clock split of the last paint() call, seconds.
struct PaintTimings {
  double build = 0.0;   ///< CPU: validation + vertex batch written into the mapped buffers (+ pigment encoding)
  double upload = 0.0;  ///< buffer growth (rare) + undercoat upload
  double draw = 0.0;    ///< GL passes, until finished
  double read = 0.0;    ///< readback
  double total() const { return build + upload + draw + read; }
};

/// Needs a current GL 4.5 core context (gpu::Context made current, gpu::loadGl done) for its whole
/// life, on the thread that created it; owns its GL objects (programs, textures, framebuffers).
class Painter {
 public:
  /// Validates the settings, loads the style's textures (builtin, or the settings' files) and
  /// compiles the programs. Throws InputError for bad settings, unreadable or misshapen brush
  /// files, or a canvas larger than the context supports (key canvas_width / canvas_height).
  explicit Painter(const PaintSettings& settings);
  ~Painter();
  Painter(Painter&&) noexcept;
  Painter& operator=(Painter&&) noexcept;
  Painter(const Painter&) = delete;
  Painter& operator=(const Painter&) = delete;

  /// Paints `strokes` in draw order (first = bottom) over the undercoat (the transferred colour
  /// field, any size, sRGB straight RGBA with 3 or 4 channels; null for none) over the
  /// background. Returns canvasWidth × canvasHeight × 4, linear premultiplied RGBA, row 0 = top
  /// (y = H/M). Throws InputError naming the stroke for a bad stroke (strokes/stroke.h
  /// invariants, non-finite colour) and for a non-finite or empty undercoat; Cancelled when
  /// ctx.cancel fires; InternalError on a GL error.
  Image paint(const std::vector<strokes::Stroke>& strokes, const Image* undercoat, const RunContext& ctx);

  /// The stroke layer of the last paint() — the strokes alone before the undercoat and ground,
  /// read back now: canvas-sized linear premultiplied RGBA (transparent style: alpha only is
  /// meaningful, its RGB are pigment latents), row 0 = top. Empty before the first paint().
  Image strokeLayer() const;

  const PaintSettings& settings() const;
  const PaintTimings& lastTimings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Straight (unassociated) linear RGBA from premultiplied: rgb / a where a > 0, else 0.
Image unpremultiply(const Image& premultiplied);

}  // namespace plume::paint
