#pragma once
/// Automatic exemplar-frame selection (paper §6, eqs. 18–22; spec learning.md §1).
///
/// Each candidate frame n has samples Φ⁽ⁿ⁾ (one standardised feature vector per valid pixel) and
/// a K-component GMM p⁽ⁿ⁾ fitted to them (eq. 18, gmm.h). The density of an exemplar set 𝓔 is
/// the average of its frames' GMMs (eq. 19); with the released code's per-component floor ε,
///   p_𝓔(x) = (1/|𝓔|) Σ_{f∈𝓔} q_f(x),  q_f(x) = Σ_k w_fk 𝒩(x; μ_fk, Σ_fk) + K·ε.
/// The criterion (eqs. 20–22) over Φ_all, the union of every frame's samples (n rows),
///   E(𝓔) = λ·N_params(𝓔)·ln n − 2 Σ_i ln p_𝓔(x_i),
///   N_params(𝓔) = |𝓔|·K·(1 + d + d(d+1)/2),  λ = λ_M / lambdaDivisor,  λ_M = ½(K−1)·d·(d+3).
/// Greedy search: step s adds the candidate that minimises E (ties: the earliest frame) and
/// stops at the first step whose E exceeds the previous step's (early stopping), or when
/// maxExemplars frames are chosen. The best candidate of the step that stopped the search is the
/// validation frame (the released code's `interpolation_frames`): the best rejected frame.
///
/// Cost (spec §1.5): ln q_f is computed once for every candidate f and every sample (float,
/// candidates × n values); a running log-sum ln Σ_{f∈𝓔} q_f makes each greedy step
/// O(candidates · n) log-add-exps. This gives the same E as re-evaluating the mixture (only the
/// summation order differs), in the log domain so no density overflows or underflows.
///
/// Deviations from the released code, each an option: chosen frames are not candidates again
/// (paper: "searches for one additional frame"; allowRepeats = true restores the multiset);
/// maxExemplars counts returned exemplars (the code's max_num_exemplars − 1). Candidate frames
/// with fewer valid samples than GMM components (including empty, fully masked frames) are not
/// candidates (listed in SelectionResult::skipped), but their samples still count in Φ_all.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "learn/gmm.h"
#include "util/run_context.h"

namespace plume::learn {

/// The released code's feature list for selection and regression (spec §0, §1.1), in order;
/// `temperature` is used only by scenes that have it.
std::vector<std::string> defaultSelectionFeatures();

/// Options of the selection, one struct for the feature extraction (selection_features.h) and
/// the search (selectExemplars, which ignores the extraction members).
struct SelectionSettings {
  /// Standardised features that enter Φ, in column order (default defaultSelectionFeatures()).
  /// A feature the scene yields in no frame is left out (noted in the result); one missing in
  /// some frames only is an InputError.
  std::vector<std::string> features = defaultSelectionFeatures();
  /// Width of the feature maps in pixels, 8..4096 (default 128, paper §6). Features are computed
  /// directly at this resolution (the camera's pixel grid is rescaled), which stands in for the
  /// released code's INTER_LINEAR downsampling of 512² maps.
  int resolution = 128;
  /// Feature quality preset: draft | standard | reference (default standard).
  std::string featureQuality = "standard";
  /// k: candidates are every k-th frame, the frames f with (f − first + 1) mod k = 0 (frames
  /// 6, 12, … for a shot starting at 1), 1..1000 (default 6, paper §6).
  int frameStep = 6;
  /// Use only the pixels inside the feature mask (default true). false = every pixel,
  /// background included, as the released code does (spec §1.1).
  bool maskedPixelsOnly = true;
  /// N_GMM, components of each frame's GMM, 1..256 (default 15, paper §6).
  int components = 15;
  /// λ = λ_M / lambdaDivisor, > 0 (default 35, paper §6). Larger → more exemplars.
  double lambdaDivisor = 35.0;
  /// Most exemplars returned, 1..64 (default 4: the paper's "1 to 4"; the released code's
  /// max_num_exemplars = 5 returns at most 4). The search runs at most maxExemplars + 1 steps so
  /// the validation frame is always defined when a candidate is left.
  int maxExemplars = 4;
  /// Per-component density floor ε of the released code, ≥ 0 (default 1e-6; 0 = paper eq. 19).
  double densityFloor = 1e-6;
  /// Let a chosen frame be chosen again (released code, multiset); default false (paper).
  bool allowRepeats = false;
  /// EM iteration cap per frame, 1..100000 (default 100).
  int emMaxIterations = 100;
  /// EM convergence on |Δ mean log-likelihood|, ≥ 0 (default 1e-3).
  double emTolerance = 1e-3;
  /// Covariance regularization of the GMMs, ≥ 0 (default 1e-6).
  double emRegularization = 1e-6;

  /// Throws InputError naming the first member out of range.
  void validate() const;
  /// The per-frame GMM settings these imply.
  GmmSettings gmmSettings() const;
};

void to_json(nlohmann::json& j, const SelectionSettings& s);
/// Strict: throws InputError for an unknown key or a wrongly typed value, naming its path.
void from_json(const nlohmann::json& j, SelectionSettings& s);

/// One frame's samples: rows are valid pixels, columns the features (SelectionData::features).
struct SelectionFrame {
  int frame = 0;
  SampleMatrix samples;
};

/// The input of selectExemplars: frames in increasing frame order (every one is a candidate).
struct SelectionData {
  std::vector<std::string> features;  ///< column names, used in error messages and output
  std::vector<SelectionFrame> frames;
  std::vector<std::string> notes;  ///< what the extraction skipped or assumed (copied into the result)
};

/// One greedy step.
struct SelectionStep {
  int frame = 0;                   ///< best candidate of the step
  double criterion = 0.0;          ///< E after adding it
  bool accepted = false;           ///< true: it became an exemplar; false: the rejected (validation) step
  std::optional<int> runnerUp;     ///< second-best candidate of the step (how decisive it was)
  double runnerUpCriterion = 0.0;  ///< E with the runner-up instead
};

/// Diagnostics of a frame's GMM fit.
struct FrameFitInfo {
  int frame = 0;
  std::int64_t samples = 0;
  int iterations = 0;
  bool converged = false;
  double meanLogLikelihood = 0.0;  ///< at the last E-step
};

struct SelectionResult {
  std::vector<int> exemplars;          ///< chosen frames, in the order chosen
  std::optional<int> validationFrame;  ///< best rejected frame, none when no candidate was left
  std::vector<SelectionStep> steps;    ///< every step run (the last is the rejected one if any)
  std::string stopReason;              ///< "criterion increased", "maximum reached", "no candidate left"
  std::vector<int> candidates;         ///< frames that had a GMM
  std::vector<std::string> skipped;    ///< frames that were not candidates, and why
  std::vector<std::string> notes;      ///< from SelectionData::notes
  std::vector<std::string> features;
  int dims = 0;              ///< d
  int components = 0;        ///< K
  std::int64_t samples = 0;  ///< n = |Φ_all|
  double lambdaMax = 0.0;    ///< λ_M
  double lambda = 0.0;       ///< λ
  std::vector<FrameFitInfo> fits;
  double fitSeconds = 0.0;      ///< GMM fits
  double densitySeconds = 0.0;  ///< ln q_f over Φ_all
  double searchSeconds = 0.0;   ///< greedy search
};

void to_json(nlohmann::json& j, const SelectionResult& r);

/// E(𝓔) of the file comment from per-frame log densities: logq[f][i] = ln q_f(x_i) (floor
/// included), for a multiset of frame indices into logq. For tests and tools; selectExemplars
/// uses the same formula incrementally.
double selectionCriterion(const std::vector<std::vector<float>>& logq, const std::vector<int>& set, int dims,
                          int components, double lambda);

/// Runs the selection. Throws InputError for invalid settings, frames with differing feature
/// counts, a non-finite sample (naming the frame and the feature), no candidate with enough
/// samples, or no sample at all; Cancelled when ctx is cancelled. Deterministic for a given
/// ctx.seed, whatever the thread count. Progress stages: "fit GMMs", "densities", "greedy search".
SelectionResult selectExemplars(const SelectionData& data, const SelectionSettings& settings, const RunContext& ctx);

}  // namespace plume::learn
