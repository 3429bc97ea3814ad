#pragma once
/// Rendering a project's shot (`plume-cli render`, the last stages of `plume-cli run`): transfer
/// (paper §7–8) → temporally coherent strokes (§9, core/strokes) → painting (§9, core/paint) →
/// PNG (sRGB, straight alpha) and EXR (linear, premultiplied) sequences, the strokes and anchor
/// state of every frame, and GIF / MP4 previews.
///
/// Output folder layout (docs/formats.md):
///   attributes/attributes_NNNN.exr + previews   transferred colour, width, length, orientation
///   frames/frame_NNNN.png, frame_NNNN.exr       the painted frames
///   strokes/strokes_NNNN.bin                    the frame's strokes in draw order
///   strokes/state_NNNN.bin                      anchor state valid for frame NNNN (to resume)
///   animation.gif [, --video FILE]              previews over an opaque background
///   render.json                                 the summary
///
/// Stroke generation is sequential within a shot: the strokes of frame f depend on the frames
/// f − S, f − 2S, … (S the frame step) down to the scene's first frame. A render of frames A:B:S
/// resumes from `strokes/state_A.bin` when an earlier render into the same folder left it (a farm
/// slice after the previous slice), else it replays the stroke stage (transfer and strokes, no
/// painting) over the frames before A on the same step grid, so any slicing of a shot gives the
/// same frames as one render.
#include <filesystem>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "learn/orientation_smoothing.h"
#include "learn/relocation.h"
#include "paint/color_optimization.h"
#include "paint/paint_settings.h"
#include "project/video.h"
#include "strokes/stroke_settings.h"
#include "util/json_reader.h"
#include "util/run_context.h"

namespace plume::project {

struct RenderSettings {
  strokes::StrokeSettings strokes;               ///< §9 stroke generation
  paint::PaintSettings paint;                    ///< style, canvas, lighting
  paint::ColorOptimizationSettings colorOptimization;  ///< transparent style, when paint.optimize_colors (Fig. 10)
  learn::RelocationSettings relocation;          ///< §8 controlled fluctuations
  learn::OrientationSmoothingSettings smoothing; ///< §8 space–time orientation smoothing
  VideoSettings video;                           ///< GIF / MP4 previews (fps defaults to the scene's)
  /// Without saved state, replay the stroke stage over the earlier frames of the step grid, so a
  /// slice equals the full render (true), or start fresh strokes at the first frame, as a new shot
  /// (false: faster, but the frames differ from a full render's).
  bool replay = true;
  bool writeExr = true;                          ///< frames/frame_NNNN.exr beside the PNGs
  bool gif = true;                               ///< animation.gif
  std::filesystem::path videoFile;               ///< extra preview (.mp4 needs ffmpeg, .gif), empty = none
};

/// The render settings a project asks for: defaults, then the manifest's `style` object
/// (`{"strokes": {...}, "paint": {...}, "color_optimization": {...}}`, keys as in the settings
/// tables; unknown keys are an InputError naming the key path), then `overrides`
/// (`strokes.KEY=VALUE`, `paint.KEY=VALUE`, `color_optimization.KEY=VALUE`).
RenderSettings renderSettingsFor(const std::filesystem::path& projectDir, const std::vector<std::string>& overrides);

/// The same for a project in memory (the app's snapshot) whose scene runs at `fps`; errors name
/// `manifest` (the manifest's path, for messages) and the key path.
struct Project;
RenderSettings renderSettingsFor(const Project& project, double fps, const std::vector<std::string>& overrides,
                                 const std::string& manifest = "project.json");

/// Applies one `group.KEY=VALUE` override. Throws InputError naming the key when unknown.
void applyRenderSetting(RenderSettings& settings, const std::string& assignment);

/// Renders `frames` (ascending, one step) of the project's shot into `out` with the project's
/// style (or `style`), painting with a GL context `gl` supplies (made current on this thread).
/// Returns the summary: per frame strokes, inserted, deleted, void ratio and seconds per stage;
/// coherence figures (strokes inserted/deleted per frame, flicker); the outputs.
json::Json renderProject(const std::filesystem::path& projectDir, const std::vector<int>& frames,
                         const std::filesystem::path& out, const std::filesystem::path& style,
                         const RenderSettings& settings, gpu::Context& gl, const RunContext& ctx);

}  // namespace plume::project
