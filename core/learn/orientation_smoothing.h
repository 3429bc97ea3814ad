#pragma once
/// Space–time smoothing of the transferred orientation field (paper §8; spec learning.md §4.3).
///
/// Per channel c ∈ {x, y}, the raw orientations s⁰ (unit, or 0 where the bases cancel) of the
/// frames f − w … f + w (clipped to the shot) solve
///   (I + Dᵀ diag(λ_s/Δx², λ_s/Δy², λ_t/Δt²) D) s = s⁰,  Δx = 1/W, Δy = 1/H, Δt = 1/fps,
/// with D the forward differences between existing neighbours (Neumann boundaries), and frame f
/// of the solution is kept and normalised, s/(|s| + 1e-16). The solve is the exact DCT solve of
/// features/spectral_smoother.h (the basis fields' machinery): one forward 2D DCT per raw frame
/// and channel, reused by every window that contains the frame, and one inverse per output.
///
/// Deviation from the released code (docs/deviations.md): p8 solves one system over all
/// processed frames, with Δt = frame_skip/24, so a frame's result depends on the frame range and
/// skip of the run. Plume solves over the window of ±w frames at the shot's NATIVE rate around
/// each output frame (w as for the bases: the smallest with ρ^(w+1) ≤ windowTolerance, 11 at
/// 24 fps), so any frame range or farm slice gives the same result for a frame. The released
/// code's unseeded ±0.001 degeneracy noise is seeded here by hash(seed, frame, pixel), so the
/// result is deterministic and independent of the thread count and of the range.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include "util/run_context.h"
#include "util/settings_table.h"

namespace plume::features {
class SpectralWindowSmoother;
}

namespace plume::learn {

struct OrientationSmoothingSettings {
  bool enabled = true;            ///< false: the output orientation is the raw one
  double lambdaSpatial = 1e-5;    ///< λ_s, ≥ 0 (default 1e-5, lambda_spatial)
  double lambdaTemporal = 0.01;   ///< λ_t, ≥ 0 (default 0.01, lambda_temporal)
  int windowRadius = -1;          ///< w in native frames; −1 (default) derived from windowTolerance
  double windowTolerance = 0.01;  ///< neglected influence ρ^(w+1) beyond the window, (0, 1) (default 0.01)
  double noise = 0.001;           ///< amplitude of the seeded uniform noise added to s⁰, in [0, 0.1] (default 0.001)
  int seed = 1;                   ///< noise seed

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// The settings table (util/settings_table.h): `smoothing.KEY` in a project's style and in
/// `plume-cli render --set`.
const std::vector<SettingsField<OrientationSmoothingSettings>>& orientationSmoothingSettingsFields();

/// Raw orientation of one frame (W·H each, x right, y up).
struct OrientationFrame {
  std::vector<float> x, y;
};

/// The DCTs of one frame's raw orientation (noise included), reused across windows.
struct OrientationSpectra {
  std::vector<float> x, y;
};

class OrientationSmoother {
 public:
  /// width × height frames of a shot at `fps` native frames per second. Throws InputError for
  /// bad settings, size or rate.
  OrientationSmoother(int width, int height, double fps, const OrientationSmoothingSettings& settings);
  ~OrientationSmoother();
  OrientationSmoother(const OrientationSmoother&) = delete;
  OrientationSmoother& operator=(const OrientationSmoother&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  /// The temporal half-width w in native frames (0 when smoothing is disabled).
  int radius() const { return radius_; }
  const OrientationSmoothingSettings& settings() const { return settings_; }

  /// The window [first, last] of `frame` in the shot [shotFirst, shotLast].
  std::pair<int, int> window(int frame, int shotFirst, int shotLast) const;

  /// Spectra of frame `frame`'s raw orientation with the seeded noise added. Throws InputError
  /// for a wrong size.
  OrientationSpectra spectra(const OrientationFrame& raw, int frame, const RunContext& ctx) const;

  /// The smoothed, normalised (eps 1e-16) frame window[centre] of a window of consecutive native
  /// frames. Throws InputError for an empty window or a bad centre.
  OrientationFrame smooth(const std::vector<const OrientationSpectra*>& window, std::size_t centre,
                          const RunContext& ctx) const;

 private:
  int width_ = 0, height_ = 0, radius_ = 0;
  OrientationSmoothingSettings settings_;
  std::unique_ptr<features::SpectralWindowSmoother> solver_;
};

/// Smoothed orientation for ascending output frames of one shot, pulling each native frame's
/// raw orientation once from `raw` (a callback, e.g. a transfer) and keeping the spectra of the
/// frames a later window still needs (a ring keyed by frame: at most 2w + 1 frames).
class OrientationStream {
 public:
  using RawSource = std::function<OrientationFrame(int frame)>;
  OrientationStream(const OrientationSmoother& smoother, int shotFirst, int shotLast, RawSource raw);

  /// The smoothed orientation of `frame` (in the shot; ascending across calls, else InputError).
  /// With smoothing disabled, the raw orientation of the frame.
  OrientationFrame next(int frame, const RunContext& ctx);
  /// How many raw frames were pulled so far (each native frame at most once).
  int rawPulled() const { return pulled_; }

 private:
  const OrientationSmoother& smoother_;
  int first_, last_;
  RawSource raw_;
  int lastOutput_;
  int pulled_ = 0;
  std::map<int, OrientationSpectra> ring_;
};

/// Mean angle in radians between the orientations of two frames over the pixels where both are
/// non-zero (|v| > 0.5); 0 when there are none. For measuring temporal coherence.
double meanAngleChange(const OrientationFrame& a, const OrientationFrame& b);

}  // namespace plume::learn
