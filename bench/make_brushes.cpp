// Regenerates the painter's builtin brush and paper textures (core/paint/brush_textures.h) and
// writes them as PNGs, by default into resources/embed/ of the source tree, where the build
// embeds them. Deterministic: the same seed gives the same pixels.
//   make_brushes [OUT_DIR (default resources/embed, run from the repository root)] [SEED]
#include <cstdio>
#include <filesystem>
#include <string>

#include "paint/brush_textures.h"
#include "util/error.h"

int main(int argc, char** argv) {
  try {
    const std::filesystem::path out = argc > 1 ? argv[1] : "resources/embed";
    const std::uint64_t seed = argc > 2 ? std::stoull(argv[2]) : plume::paint::kBrushSeed;
    std::filesystem::create_directories(out);
    for (plume::paint::BuiltinTexture t : plume::paint::kAllBuiltinTextures) {
      const std::filesystem::path path = out / std::string(plume::paint::builtinTextureFile(t));
      plume::writeImage(path, plume::paint::generateTexture(t, seed));
      std::printf("%s\n", path.string().c_str());
    }
    return 0;
  } catch (const plume::Error& e) {
    std::fprintf(stderr, "make_brushes: %s\n", e.what());
    return e.exitCode();
  }
}
