#pragma once
/// The ten screen-space basis fields (paper §5.4; spec §6) and their space-time smoothing.
///
/// Each pair comes from one 2D vector field a (x right, y up; see features/image_ops.h):
///   intensity_gradient        B-spline gradient (spec §3.3) of the tone-mapped lightness
///                             (paper §5.2.1; the released code differentiates raw L*, which
///                             has the same direction but another magnitude)
///   silhouette_guided         B-spline gradient of the distance from silhouettes (eq. 17)
///   apparent_normal           (n_x, n_y) of the view-space apparent normal (eq. 12)
///   apparent_relative_velocity (v_u, v_v) of eq. (14), omitted when there is no velocity
///   mean_free_path_gradient   B-spline gradient of the apparent mean free path (eq. 16)
/// `<pair>_perp` = a/|a| (the normalised input: across iso-lines for gradients and normals, along
/// the motion for velocity) and `<pair>_para` = perp rotated by −90° (clockwise on screen with
/// y up): para = (perp_y, −perp_x). The released code uses +90° for its raw fields and −90° for
/// the smoothed ones that are used downstream (spec §6.2); Plume uses −90° for both so the raw
/// and smoothed sets agree. Where |a| ≤ normGuard (in a's own units, spec §6.1: 1e-5) both are
/// the zero vector.
///
/// Smoothing (spec §6.2): per channel, the perp fields of a run of frames solve
///   (W + Dᵀ Λ D) s = W s⁰,  s⁰ = a/(|a| + 1e-16),
/// with D the forward differences between x-, y- and time-neighbours (Neumann: only existing
/// pairs), Λ = diag(λ_s/Δx², λ_s/Δy², λ_t/Δt²), Δx = 1/W, Δy = 1/H, Δt = frameStep/fps, and W the
/// data weight (1 everywhere, as in the released code, or a mask-derived weight). The result
/// is normalised per pixel (eps 1e-16) and para is recomputed from it, except where its length
/// is below kSmoothedZero: there (far from any data, where the exact solution has decayed below
/// the solvers' precision) the basis is the zero vector instead of a unit vector pointing in
/// the direction of round-off. The released code solves
/// one system over the whole shot, so every frame depends on every other; Plume solves it over
/// the window [f − w, f + w] (clipped to the shot) and keeps frame f, so a frame depends only on
/// its neighbours. The influence of frame f + k on f decays at least as ρ^|k| with
/// ρ = 1 + 1/(2a) − √((1 + 1/(2a))² − 1), a = λ_t/Δt² (a pure temporal chain; spatial coupling
/// only speeds the decay); the default w is the smallest with ρ^(w+1) ≤ windowTolerance
/// (RisingSmoke, 24 fps, step 1: a = 5.76, ρ = 0.661, w = 11).
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "features/image_ops.h"
#include "util/run_context.h"

namespace plume::features {

/// Smoothed vectors shorter than this (the inputs are unit vectors) are set to zero.
inline constexpr double kSmoothedZero = 1e-5;

/// Names of the five pairs; the basis names are `<pair>_perp` and `<pair>_para`.
inline constexpr std::string_view kBasisPairNames[5] = {"intensity_gradient", "silhouette_guided", "apparent_normal",
                                                        "apparent_relative_velocity", "mean_free_path_gradient"};

/// A normalised vector field and its −90° rotation.
struct BasisPair {
  VectorField perp;  ///< a/|a|, or 0 where |a| ≤ guard
  VectorField para;  ///< (perp_y, −perp_x)
};

/// perp = a/|a| where |a| > guard (else 0) and para = (perp_y, −perp_x) (spec §6.1).
BasisPair normalizeAndRotate(const VectorField& a, double guard = 1e-5);

/// The −90° rotation (x, y) → (y, −x) of every vector.
VectorField rotateClockwise(const VectorField& v);

/// Inputs of the raw basis fields of one frame, all W×H images (row 0 at the top). A null
/// pointer omits that pair (velocity is null for scenes without velocity).
struct BasisSources {
  int width = 0;
  int height = 0;
  const std::vector<float>* lightness = nullptr;           ///< tone-mapped lightness (intensity_l_tonemapped)
  const std::vector<float>* silhouetteDistance = nullptr;  ///< eq. (17), any unit
  const std::vector<float>* normalX = nullptr;             ///< apparent_normal_x (screen right)
  const std::vector<float>* normalY = nullptr;             ///< apparent_normal_y (screen up)
  const std::vector<float>* velocityU = nullptr;           ///< apparent_relative_velocity_u (right)
  const std::vector<float>* velocityV = nullptr;           ///< apparent_relative_velocity_v (up)
  const std::vector<float>* meanFreePath = nullptr;        ///< mean_free_path (eq. 16)
};

/// Basis fields of one frame and the two norms the feature set takes from them.
struct BasisFields {
  int width = 0;
  int height = 0;
  std::map<std::string, VectorField> fields;  ///< `<pair>_perp`, `<pair>_para`
  std::vector<float>
      intensityGradientNorm;        ///< |∇ lightness| per pixel → intensity_l_gradient (empty when no lightness)
  std::vector<float> velocityNorm;  ///< |v| → apparent_relative_velocity_norm (empty when no velocity)

  bool has(const std::string& name) const { return fields.count(name) != 0; }
  /// Field by name; throws InternalError when absent.
  const VectorField& field(const std::string& name) const;
};

/// Raw basis fields of one frame (spec §6.1). normGuard: see the header comment.
/// Throws InputError when a given image has the wrong size.
BasisFields computeBasisFields(const BasisSources& sources, const RunContext& ctx, double normGuard = 1e-5);

/// Parameters of the space-time smoothing (spec §6.2).
struct BasisSmoothingSettings {
  /// λ_s, ≥ 0 (default 1e-5, RisingSmoke's lambda_spatial).
  double lambdaSpatial = 1e-5;
  /// λ_t, ≥ 0 (default 1e-2, lambda_temporal).
  double lambdaTemporal = 1e-2;
  /// Native frame rate of the shot in frames per second, > 0 (default 24).
  double framesPerSecond = 24.0;
  /// Frame step between consecutive frames of the run, ≥ 1 (default 1), so Δt = step/fps.
  int frameStep = 1;
  /// Half-width w of the temporal window in frames of the run; −1 (default) derives it from
  /// windowTolerance (see the header comment), 0 smooths in space only.
  int windowRadius = -1;
  /// Largest neglected influence ρ^(w+1) of a frame beyond the window, (0, 1) (default 0.01).
  double windowTolerance = 0.01;
  /// Conjugate-gradient stop: ‖r‖ ≤ tolerance·‖b‖, (0, 1) (default 1e-5, as SciPy's CG).
  double tolerance = 1e-5;
  /// Conjugate-gradient iteration cap, ≥ 1 (default 2000).
  int maxIterations = 2000;
  /// Data weight outside the mask when masks are given, (0, 1] (default 0.01); inside it is
  /// 1, in between linear in the mask value. Without masks the weight is 1 everywhere.
  double outsideWeight = 0.01;

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// The temporal window half-width w the settings give (windowRadius, or the derived default).
int temporalWindowRadius(const BasisSmoothingSettings& settings);

/// Smooths one vector field over a window of consecutive frames of the run and returns the
/// frame window[centre], normalised per pixel (spec §6.2). The window should be
/// [f − w, f + w] ∩ shot, with w = temporalWindowRadius(settings); frames are 1 frameStep apart.
/// masks: empty, or one mask image (values in [0, 1]) per window frame for the data weight.
/// Throws InputError for mismatched sizes or an empty window.
VectorField smoothVectorWindow(const std::vector<const VectorField*>& window, std::size_t centre,
                               const BasisSmoothingSettings& settings, const RunContext& ctx,
                               const std::vector<const std::vector<float>*>& masks = {});

/// Smooths every `_perp` field of window[centre] with smoothVectorWindow and recomputes its
/// `_para` (norm images are copied from the centre frame). Every frame of the window must hold
/// the same fields. Throws InputError otherwise.
BasisFields smoothBasisWindow(const std::vector<const BasisFields*>& window, std::size_t centre,
                              const BasisSmoothingSettings& settings, const RunContext& ctx,
                              const std::vector<const std::vector<float>*>& masks = {});

/// The window [first, last] of frame `frame` in a run of `count` frames: [f − w, f + w] ∩
/// [0, count − 1], w = temporalWindowRadius(settings).
struct FrameWindow {
  std::size_t first = 0;
  std::size_t last = 0;
};
FrameWindow temporalWindow(std::size_t count, std::size_t frame, const BasisSmoothingSettings& settings);

/// smoothBasisWindow over the window of `frame` in a whole run (shot[i] is frame i of the run,
/// frames frameStep apart): only shot[first..last] are read, so frames outside the window do not
/// change the result. masks: empty or one per shot frame.
BasisFields smoothBasisInShot(const std::vector<const BasisFields*>& shot, std::size_t frame,
                              const BasisSmoothingSettings& settings, const RunContext& ctx,
                              const std::vector<const std::vector<float>*>& masks = {});

}  // namespace plume::features
