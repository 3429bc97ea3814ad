#pragma once
/// The input of exemplar-frame selection from a scene (paper §6; spec learning.md §1.1):
/// candidate frames, their standardised feature vectors at the selection resolution, one matrix
/// of samples per frame.
///
/// - Candidates are every k-th frame of the scene's range: f = first + k − 1, first + 2k − 1, …
///   (6, 12, …, 120 for frames 1..120 and k = 6, as the released code's start/skip). A shot
///   shorter than k frames uses its last frame.
/// - Features are computed with the `featureQuality` preset at `resolution` pixels wide (the
///   camera's aspect kept): computing at 128² directly replaces the released code's resizing of
///   512² maps (its INTER_LINEAR 4:1 reduction averages only 2 of every 4 source pixels, so it
///   samples the maps much like a direct 128² render does).
/// - Standardisation (features/standardize.h) uses statistics pooled over the candidate frames
///   only (the released code pools over its p3 run; the selection sees the same frames it
///   scores). Note that Plume's standardised transmittance is 2T − 1 (paper §5.3).
/// - Rows are the pixels inside the feature mask (`mask` = 1) when maskedPixelsOnly, else all
///   pixels; columns follow SelectionSettings::features, leaving out features that no frame has.
#include "learn/exemplar_selection.h"
#include "scene/scene.h"

namespace plume::learn {

/// The candidate frames of a frame range for step k (see the file comment).
std::vector<int> candidateFrames(int first, int last, int step);

/// Computes the selection input for a scene. Throws InputError for bad settings, a requested
/// feature present in some frames only, or a non-finite feature value (naming the frame and the
/// feature); Cancelled when ctx is cancelled. Progress stage: "selection features".
SelectionData computeSelectionData(const scene::Scene& scene, const SelectionSettings& settings, const RunContext& ctx);

}  // namespace plume::learn
