#pragma once
/// Painting a layer with a round brush, on the CPU: dabs stamped along the pointer's path,
/// combined within one drag by their maximum coverage (so a drag never exceeds the brush's
/// opacity, however often it crosses itself, as in Krita and Photoshop), then composited over
/// the pixels the layer had before the drag. The pixels a drag first touches are backed up tile
/// by tile, so the drag ends as one LayerPatch holding only its dirty rectangle.
///
/// Coordinates are layer pixels with pixel centres at integers (x right, y down).
#include <array>
#include <memory>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "ui/commands.h"

namespace plume::ui {

struct BrushSettings {
  float size = 24.0f;       ///< diameter in layer pixels, [1, 1024]
  float hardness = 0.8f;    ///< fraction of the radius painted at full strength, [0, 1]
  float opacity = 1.0f;     ///< coverage at the brush's centre, [0, 1]
  glm::vec3 color{0.9f, 0.55f, 0.2f};      ///< primary colour, sRGB-encoded [0, 1]
  glm::vec3 secondary{0.1f, 0.15f, 0.4f};  ///< the colour X swaps in
  /// Dab spacing as a fraction of the diameter (smaller: smoother, slower), (0, 1].
  float spacing = 0.1f;
  /// The region brush's colour: the current label's (region layers hold exact label colours,
  /// painted where the brush covers at least half a pixel, never blended).
  glm::vec3 labelColor{1.0f, 0.0f, 0.0f};
};

/// The brush's coverage at distance `d` from the dab's centre, in [0, opacity]: full inside
/// hardness·radius, a smoothstep falloff to 0 at the radius, and a one-pixel anti-aliased rim.
float brushCoverage(const BrushSettings& brush, float d);

enum class BrushMode {
  Paint,  ///< colour "over" the layer (colour layer), towards 1 (mask), the label colour (regions)
  Erase,  ///< alpha (colour layer) or value (mask) towards 0; regions to unlabelled
};

/// One drag of the brush over one layer of one exemplar.
class BrushStroke {
 public:
  /// Starts a drag on `layer` of `frame`. An empty layer is created transparent — except a
  /// mask the drag erases, which starts as all medium (1).
  BrushStroke(learn::ExemplarAnnotation& exemplar, LayerKind kind, BrushMode mode, const BrushSettings& brush);

  /// Dabs from the previous position to `p` (the first call dabs at `p` only). Returns the
  /// rectangle of pixels that changed (empty when none did).
  PixelRect dabTo(learn::ExemplarAnnotation& exemplar, glm::vec2 p);

  /// The drag as one command (already applied), or null when it changed nothing; in that case a
  /// layer the drag created is emptied again.
  std::unique_ptr<LayerPatch> finish(learn::ExemplarAnnotation& exemplar);

 private:
  static constexpr int kTile = 64;
  struct Tile {
    std::vector<float> before;    ///< the layer's pixels of the tile before the drag
    std::vector<float> coverage;  ///< the drag's coverage so far, per pixel
  };
  PixelRect dab(Image& layer, glm::vec2 c);
  Tile& tile(const Image& layer, int tx, int ty);
  void composite(float* px, const float* before, float coverage) const;

  int frame_;
  LayerKind kind_;
  BrushMode mode_;
  BrushSettings brush_;
  bool created_;
  float fill_ = 0.0f;  ///< the value a created layer starts with
  bool started_ = false;
  glm::vec2 last_{0.0f};
  float carry_ = 0.0f;  ///< distance walked since the last dab
  int tilesX_, tilesY_;
  std::vector<std::unique_ptr<Tile>> tiles_;
  PixelRect dirty_;
};

}  // namespace plume::ui
