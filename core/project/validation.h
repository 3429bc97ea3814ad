#pragma once
/// The check of a learned style on the project's validation frame: exemplar selection names the
/// best frame it rejected (learn/exemplar_selection.h); when the artist paints that frame too,
/// it is held out of training (project::usableExemplars) and the style's prediction there is
/// compared with the painting — the error an artist can watch while painting the others.
#include <optional>

#include "learn/annotation.h"
#include "learn/densify.h"
#include "learn/style.h"
#include "learn/training_data.h"
#include "project/project.h"
#include "util/json_reader.h"
#include "util/run_context.h"

namespace plume::project {

/// Mean errors of a prediction over the painted pixels of the validation frame (mask > ½, or
/// the colour layer's alpha > ½ without a mask).
struct ValidationError {
  int frame = 0;
  long pixels = 0;                   ///< the pixels compared
  double colorDeltaE = 0.0;          ///< CIE ΔE*ab of the colour
  double widthRelative = 0.0;        ///< |predicted − painted| / painted stroke width
  double lengthRelative = 0.0;       ///< the same for stroke length
  double orientationDegrees = 0.0;   ///< angle between the predicted and the painted direction
};

/// The painted validation exemplar of `p` (colour and strokes), or null: none named, not an
/// exemplar, or not painted yet.
const learn::ExemplarAnnotation* paintedValidationExemplar(const Project& p);

/// Transfers `stack` (the validation frame's features) with `style` — no fluctuations, its
/// orientation unsmoothed — and compares it with `exemplar`'s colour layer and densified strokes
/// (`dense` when given: the densification of its strokes at the features' size). Throws
/// InputError when the exemplar's size differs from the features' or no pixel is painted.
ValidationError validationError(const learn::Style& style, const learn::FeatureStack& stack,
                                const learn::ExemplarAnnotation& exemplar, const RunContext& ctx,
                                const learn::DenseAnnotation* dense = nullptr);

json::Json toJson(const ValidationError& e);

}  // namespace plume::project
