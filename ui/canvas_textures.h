#pragma once
/// GL textures mirroring what the canvas shows, owned by the UI thread: the painted layers of
/// each exemplar (updated by dirty rectangle from the Document's changes, never whole per dab)
/// and the feature views (uploaded once, when first drawn). Layers are shown as RGBA8: the
/// colour layer as painted (straight alpha), the mask as a dark veil where the exemplar is not
/// medium.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <imgui.h>

#include "gpu/gl_objects.h"
#include "ui/commands.h"
#include "ui/feature_views.h"

namespace plume::ui {

/// RGBA8 texels of a layer's rectangle as the canvas shows them.
std::vector<std::uint8_t> layerTexels(const Image& layer, LayerKind kind, const PixelRect& rect);

ImTextureID imguiTexture(const gpu::Texture2D& texture);

class CanvasTextures {
 public:
  /// Applies the document's changes: uploads changed rectangles, drops textures of exemplars
  /// that were removed. Returns the number of texels uploaded (for the benchmarks).
  std::size_t sync(const project::Project& project, const std::vector<Change>& changes);
  /// Forgets everything (another project was opened).
  void clear();

  /// The texture of a layer, made and uploaded whole on first use; null when the layer is empty.
  const gpu::Texture2D* layer(const project::Project& project, int frame, LayerKind kind);
  /// The texture of a feature view, uploaded on first use (and again when `version` changes).
  const gpu::Texture2D* view(int frame, const FeatureView& view, std::uint64_t version = 0);

 private:
  std::map<std::pair<int, LayerKind>, gpu::Texture2D> layers_;
  struct ViewTexture {
    gpu::Texture2D texture;
    std::uint64_t version = 0;
  };
  std::map<std::pair<int, std::string>, ViewTexture> views_;
};

}  // namespace plume::ui
