#pragma once
/// Training a project's style from its painted exemplars and transferring it to frames (paper
/// §7; `plume-cli train` and `plume-cli transfer`).
///
/// Features come from the project's feature folder `PROJECT/features` (computed on demand with
/// the project's preset and overrides; the shot statistics are shared by every run into it, so
/// exemplar and transfer frames are standardised alike). An exemplar's targets are its painted
/// colour layer (RGBA; RGB gets alpha 1), its strokes densified at the exemplar size
/// (learn/densify.h), its mask as the orientation alpha and its region layer as labels (each
/// distinct colour one label, numbered in order of first appearance). The style is saved to
/// `PROJECT/style.json`.
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "features/feature_run.h"
#include "learn/densify.h"
#include "learn/exemplar_from_render.h"
#include "learn/orientation_smoothing.h"
#include "learn/style.h"
#include "learn/transfer.h"
#include "project/project.h"
#include "project/validation.h"
#include "scene/scene.h"
#include "util/json_reader.h"
#include "util/run_context.h"

namespace plume::project {

/// The project's feature folder, `PROJECT/features`.
std::filesystem::path featureFolder(const std::filesystem::path& dir);

/// The feature run options of the project (its preset and `--set` overrides) for `frames`,
/// writing into its feature folder.
features::FeatureRunOptions projectFeatureOptions(const std::filesystem::path& dir, const Project& project,
                                                  const std::vector<int>& frames);

/// Draft features: what the app's painted timeline reads (bench_draft_features: about 8× faster
/// to compute than the standard preset at 512 px, colour within ΔE 2 of the style's transfer of
/// the project's own features). The draft preset at half the project's width (at least 64 px),
/// the project's other overrides, standardised with the project's shot statistics (so the values
/// line up with what the style was trained on), in `PROJECT/features/draft`.
std::filesystem::path draftFeatureFolder(const std::filesystem::path& dir);
features::FeatureRunOptions draftFeatureOptions(const std::filesystem::path& dir, const Project& project,
                                                const std::vector<int>& frames);
/// Computes what `request` needs of the draft frames of `frames` and they lack. The project's
/// shot statistics must be in its feature folder (they are once any frame's features are: else
/// InputError).
double ensureDraftFeatures(const std::filesystem::path& dir, const Project& project, const scene::Scene& scene,
                           const std::vector<int>& frames, const RunContext& ctx,
                           const features::FeatureRequest& request = features::FeatureRequest::all());

/// Computes into the feature folder what `request` needs of the frames of `frames` and they do
/// not hold yet — a frame that is absent in full, one that holds some layers only what it lacks
/// (with the temporal neighbours their bases need) — each computed frame with its intensity view
/// (`preview_intensity_NNNN.png`, features/feature_io.h) when it has the intensity; returns the
/// seconds it took (0 when nothing was missing).
/// Throws InputError for frames outside the scene, Cancelled when cancelled.
/// `report`, when given, gets {"request", "plan": computed and skipped channels and why,
/// "frames_computed", "stage_seconds": per engine stage over the computed frames}.
double ensureFeatures(const std::filesystem::path& dir, const Project& project, const scene::Scene& scene,
                      const std::vector<int>& frames, const RunContext& ctx,
                      const features::FeatureRequest& request = features::FeatureRequest::all(),
                      json::Json* report = nullptr);

/// What `request` needs of the frame `frame` in the project's feature folder and the frame does
/// not hold (empty() when nothing; everything when the frame is absent): the app's views
/// complete a frame that a transfer computed only the style's layers of.
features::FeatureRequest missingFeatures(const std::filesystem::path& dir, const Project& project,
                                         const scene::Scene& scene, int frame,
                                         const features::FeatureRequest& request = features::FeatureRequest::all());

/// What transferring `style` to a frame and painting it read of the frame's features: the
/// features its models use, its orientation bases, the mask, the velocity (stroke advection) and
/// the lightness (the render report's flicker measure).
features::FeatureRequest transferRequest(const learn::Style& style);

/// The standardised feature stack of a frame of the project's feature folder (it must be there).
learn::FeatureStack exemplarStack(const std::filesystem::path& dir, int frame);

/// The exemplars training can use — those with a colour layer and strokes — in frame order;
/// `reasons`, when given, gets one line per exemplar left out. The painted validation frame
/// (project/validation.h) is held out, unless no other exemplar is painted.
std::vector<const learn::ExemplarAnnotation*> usableExemplars(const Project& project,
                                                              std::vector<std::string>* reasons = nullptr);

/// One exemplar's training frame: its feature stack and targets — the painted colour layer
/// (RGBA; RGB gets alpha 1), the strokes densified at the feature size (densification warnings
/// appended to `warnings`), the mask as the orientation alpha, the region layer as labels
/// (`labelIds`: regionLabelIds of the project, so a label has the same id in every exemplar).
/// `dense`, when given, is the strokes' densification already made (the app keeps it while only
/// the colour layer changes). Throws InputError (context `where`) when the layers do not match
/// the features' size.
learn::TrainingFrame trainingFrame(const learn::ExemplarAnnotation& exemplar, learn::FeatureStack stack,
                                   const std::map<LabelColor, int>& labelIds, const ErrorContext& where, std::vector<std::string>& warnings,
                                   const RunContext& ctx, const learn::DenseAnnotation* dense = nullptr);

/// Why region labels will not be used when some of `usable` have a region layer and others do
/// not ("" when all or none have one).
std::string partialRegionsWarning(const std::vector<const learn::ExemplarAnnotation*>& usable);

/// A region layer as label ids (0 where it is transparent).
std::vector<int> regionLabels(const Image& regions, const std::map<LabelColor, int>& ids);

/// The shot's standardisation statistics, from the sidecar of a frame in the feature folder.
features::StandardizationStats shotStatistics(const std::filesystem::path& dir, int frame);

struct TrainReport {
  learn::Style style;
  learn::StyleTimings timings;
  double featureSeconds = 0.0;
  std::vector<std::string> warnings;  ///< densification warnings, per exemplar
  std::filesystem::path stylePath;
  std::optional<ValidationError> validation;  ///< on the painted, held-out validation frame
};

/// The style's error on the project's painted validation frame when it was held out of `style`'s
/// training (else none); `stackOf` gives a frame's feature stack.
std::optional<ValidationError> heldOutValidation(const Project& project, const learn::Style& style,
                                                 const std::function<learn::FeatureStack(int)>& stackOf,
                                                 const RunContext& ctx);

/// Trains on every usable exemplar (usableExemplars) and checks the style on the held-out
/// validation frame when it is painted. Throws InputError naming the
/// project file or exemplar frame when none is usable, or an exemplar's layers do not match
/// the feature size.
TrainReport trainProject(const std::filesystem::path& dir, const learn::StyleSettings& settings, const RunContext& ctx);

/// The frame as rendered (intensity, transmittance) over the scene's background, for exemplars
/// in the scene's own colours.
learn::RenderedFrame renderedFrame(const features::FrameFeatures& raw, glm::vec3 background);

/// Replaces every exemplar of the project with one made from its frame's features
/// (learn/exemplar_from_render.h), in the frames' rendered colours by default (one exposure for
/// all, renderExposure, unless the settings give one), recording the feature frame's input hash
/// in `made_from`, and saves the project. Returns the number of strokes per exemplar frame.
/// An exemplar an artist has painted (a colour layer or strokes not made from its render) is not
/// replaced without `force`: InputError naming its frames (exit 3), before anything is written.
std::vector<std::pair<int, int>> exemplarsFromRender(const std::filesystem::path& dir,
                                                     const learn::RenderExemplarSettings& settings,
                                                     const RunContext& ctx, bool force = false);

/// Transfers the project's style (or `style`, when given) to `frames` (any order; duplicates
/// dropped; processed ascending), writing per frame `attributes_NNNN.exr` (color.R/G/B/A
/// sRGB-encoded as painted, width, length, orientation.x/.y — the smoothed orientation —,
/// orientation_raw.x/.y — the per-frame transferred one —, label) and previews
/// (`attributes_color_NNNN.png`, `attributes_orientation_NNNN.png`, smoothed) into `out`, the
/// colour queries displaced by the controlled fluctuations of `relocation` (learn/relocation.h;
/// Δ to the style's exemplar frames).
///
/// Orientation smoothing (learn/orientation_smoothing.h, paper §8): each output frame's
/// orientation is smoothed over the native frames f − w … f + w of the scene's range, so the
/// result for a frame is the same whatever the requested frames (a farm slice equals the full
/// run). Features are computed for those neighbours too (into PROJECT/features). Every native
/// frame a window needs is read and transferred once: output frames fully, neighbours for
/// their orientation only, and the DCT spectra of the last 2w + 1 frames are kept in a ring, so
/// a contiguous range costs one full transfer per output frame plus 2w orientation-only
/// transfers at its ends.
///
/// Inputs the shot lacks (a feature or basis the style uses, e.g. temperature): the style is
/// refitted once for the whole run by learn/style.h adaptStyle, with a warning (logged and in
/// the summary's `warnings`, `refitted_without`).
///
/// Returns the summary (per-frame seconds, smoothing cost, ranges, all finite).
json::Json transferProject(const std::filesystem::path& dir, const std::vector<int>& frames,
                           const std::filesystem::path& out, const std::filesystem::path& style, const RunContext& ctx,
                           const learn::RelocationSettings& relocation = {},
                           const learn::OrientationSmoothingSettings& smoothing = {});

}  // namespace plume::project
