#pragma once
/// Exact solve of the basis smoothing system of a temporal window (spec §6.2) by the discrete
/// cosine transform, for the unit data weight the released code uses.
///
/// With W = I the operator I + Λ_x L_x + Λ_y L_y + Λ_t L_t is a sum of Kronecker factors of
/// Neumann path Laplacians (forward differences between existing neighbours only), each
/// diagonalised by the DCT-II: L_N has eigenvalues ν_k = 2 − 2cos(πk/N) with eigenvectors
/// cos(πk(i + ½)/N). So the solution is the data's 3D DCT divided by
/// 1 + Λ_x ν_kx + Λ_y ν_ky + Λ_t ν_kt — exact, no iteration, no tolerance. Only the centre frame
/// c of the window is needed, so with Ŝ_j the 2D DCT of frame j,
///   ŝ_c(ω) = Σ_j G_j(ω) Ŝ_j(ω),  G_j(ω) = Σ_k φ_k(c) φ_k(j) / (1 + λ(ω) + Λ_t ν_k),
/// with φ_k the orthonormal temporal DCT basis and λ(ω) = Λ_x ν_kx + Λ_y ν_ky. The 2D transform
/// of a frame is computed once and reused by every window containing it (a run computes each
/// frame's transforms once), and G depends only on (window length, centre position), so a run's
/// interior frames share one table. Cost per frame and scalar field: one forward and one inverse
/// 2D DCT (FFTW) and n multiply-adds per pixel. The conjugate-gradient solver in basis_fields.h
/// remains for mask-weighted data (W ≠ I); the two agree to the CG tolerance (tested).
///
/// Transforms are single precision (unit vectors; error ~1e-6); weights are computed in double.
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "features/basis_fields.h"

namespace plume::features {

class SpectralWindowSmoother {
 public:
  /// width × height images; settings as for smoothVectorWindow (frameStep, fps, λ_s, λ_t;
  /// outsideWeight and the CG settings are not used). Throws InputError for bad settings.
  SpectralWindowSmoother(int width, int height, const BasisSmoothingSettings& settings);
  ~SpectralWindowSmoother();
  SpectralWindowSmoother(const SpectralWindowSmoother&) = delete;
  SpectralWindowSmoother& operator=(const SpectralWindowSmoother&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  /// The 2D DCT-II of one scalar image (width·height values, row-major). Thread-safe.
  std::vector<float> forward(const std::vector<float>& image) const;

  /// The smoothed centre frame of a window from its frames' forward() transforms, frames one
  /// frameStep apart. Thread-safe. Throws InputError for an empty window, a bad centre or a
  /// transform of the wrong size.
  std::vector<float> solveCentre(const std::vector<const std::vector<float>*>& spectra, std::size_t centre) const;

 private:
  using Weights = std::vector<float>;  ///< n planes of width·height
  std::shared_ptr<const Weights> weights(std::size_t n, std::size_t centre) const;

  int width_ = 0;
  int height_ = 0;
  double cx_ = 0.0, cy_ = 0.0, ct_ = 0.0;
  void* forwardPlan_ = nullptr;
  void* inversePlan_ = nullptr;
  mutable std::mutex mutex_;
  mutable std::map<std::pair<std::size_t, std::size_t>, std::shared_ptr<const Weights>> weights_;
};

/// Smoothed basis fields of frame window[centre] from the spectra of every `_perp` field of the
/// window's frames: spectra[j] maps "<pair>_perp" → {DCT of x, DCT of y} of frame j's
/// normalised a/(|a| + 1e-16). The result holds each smoothed `_perp` (renormalised per pixel,
/// eps 1e-16) and its `_para` = (perp_y, −perp_x). Throws InputError when a frame lacks a field.
struct BasisSpectra {
  std::map<std::string, std::pair<std::vector<float>, std::vector<float>>> fields;
};
/// The spectra of one frame's raw basis fields (its `_perp` fields only).
BasisSpectra basisSpectra(const SpectralWindowSmoother& smoother, const BasisFields& raw, const RunContext& ctx);
BasisFields smoothBasisSpectral(const SpectralWindowSmoother& smoother, const std::vector<const BasisSpectra*>& window,
                                std::size_t centre, const RunContext& ctx);

}  // namespace plume::features
