#pragma once
/// A plot of the selection criterion E (paper eq. 21) against the number of exemplars, drawn on
/// the CPU: axes with tick labels (a built-in 3×5 bitmap font), a line through the steps, filled
/// dots for accepted steps and a hollow red dot for the rejected (validation) step, and each
/// step's frame number above its dot.
#include <filesystem>

#include "learn/exemplar_selection.h"
#include "util/image.h"

namespace plume::learn {

/// RGB image (linear values in [0, 1]; write without sRGB encoding), width and height in pixels
/// ≥ 160 × 120. An empty result (no step) gives axes only.
Image plotCriterion(const SelectionResult& result, int width = 640, int height = 400);

/// plotCriterion written as PNG (or any writeImage format) to `path`.
void writeCriterionPlot(const std::filesystem::path& path, const SelectionResult& result, int width = 640,
                        int height = 400);

}  // namespace plume::learn
