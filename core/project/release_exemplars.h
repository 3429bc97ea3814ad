#pragma once
/// Import of the released code's exemplars into a Plume project (`plume-cli import-exemplars
/// PROJECT DIR`; spec learning.md §2.1, formats.md `exemplar_file_templates`).
///
/// DIR is the release's exemplar folder (`assets/<Scene>/exemplar`) or a folder holding one
/// named `exemplar`. Per frame NNN (the number in the file name, `%03d`: 114, or 1200):
///   - `annotation_NNN.json`: the strokes (learn/annotation.h readReleaseAnnotations; the
///     release's normalised Y-down coordinates are Plume's, so they are used unchanged);
///   - `exemplar_NNN.png`: the painted colour layer, RGBA as painted (RGB gets alpha 1);
///   - `alpha_NNN.png` (optional): only its alpha channel is used (grey images: the grey value),
///     as the mask restricting the orientation fit (spec §2.1); absent: no mask.
/// Images keep Plume's orientation (row 0 at the top): the release flips its PNGs to Y-up on
/// load, Plume reads them as they are on disk, so the pixels are the same.
///
/// Each imported frame replaces the project's exemplar of that frame (colour, strokes, mask;
/// its region layer is kept, `made_from` cleared) or is added; the project is saved
/// crash-safely (project.h). Errors (InputError naming the file): a frame with an annotation
/// but no exemplar image or the reverse, an alpha image of another size than its exemplar, an
/// exemplar of another size than the project's existing exemplar of that frame, a folder with
/// no annotation, unreadable files.
#include <filesystem>
#include <vector>

#include "util/run_context.h"

namespace plume::project {

/// Imports every exemplar frame of `releaseDir` into the project `projectDir` (which must
/// exist); returns the imported frame numbers, ascending.
std::vector<int> importReleaseExemplars(const std::filesystem::path& projectDir,
                                        const std::filesystem::path& releaseDir, const RunContext& ctx);

}  // namespace plume::project
