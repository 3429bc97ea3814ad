#pragma once
/// Orientation regression: a linear combination of the basis fields with
/// feature-dependent weights (paper §7, eq. 2; spec learning.md §3.4).
///
///   a_j(u) = Σ_k Θ_jk w_k(u),  w = (1, f_1, …, f_p),
///   d̂(u) = Σ_j a_j(u) b_j(u),  d(u) = d̂/(|d̂| + 1e-16).
///
/// Θ (nb × (p+1), basis outer, feature inner, k = 0 the constant) minimises
/// Σ_{u∈Ω} |Σ_jk Θ_jk w_k b_j − d*|² over the training pixels
/// Ω = {u : clip(|d*|², 0, 1)·α(u)·min_j |b_j(u)|² > 0.5} (m is a threshold,
/// not a weight). Deviation (documented): the min over j runs over the bases
/// that are non-zero somewhere in the frame, so a basis that is identically
/// zero (nothing there to follow) does not empty Ω.
///
/// Normal equations with the Kronecker structure, never the 2|Ω| × nb(p+1)
/// design matrix: AᵀA = Σ_u (B(u)ᵀB(u)) ⊗ (w wᵀ), Aᵀy = Σ_u (B(u)ᵀd*) ⊗ w, with
/// B = [b_1 … b_nb] (2 × nb). The sums are kept as M[(j ≤ j'), (k ≤ k')] = Σ_u
/// (b_j·b_j') w_k w_k' (a GEMM per block of pixels, double precision), so the
/// system of any feature subset is a sub-block (feature selection), and per
/// spatial fold (training_data.h spatialFold), so held-out errors are quadratic
/// forms. The final solve is the minimum-norm least-squares solution through a
/// symmetric eigendecomposition of AᵀA with eigenvalues ≤ 1e-12·λ_max treated
/// as zero (the reference's SVD lstsq on exactly dependent columns: constant
/// features, collinear features).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "learn/training_data.h"
#include "util/run_context.h"

namespace plume::learn {

/// Kronecker-structured normal equations over all d features (w has P = d + 1
/// entries).
struct OrientationSums {
  int nb = 0;         ///< bases
  int P = 0;          ///< 1 + features
  double n = 0.0;     ///< training pixels
  Eigen::MatrixXd m;  ///< nb(nb+1)/2 × P(P+1)/2
  Eigen::MatrixXd r;  ///< nb × P: Σ (b_j·d*) w_k
  double yy = 0.0;    ///< Σ |d*|²

  OrientationSums() = default;
  OrientationSums(int bases, int inputs);
  OrientationSums& operator+=(const OrientationSums& o);
  OrientationSums& operator-=(const OrientationSums& o);
  /// AᵀA and Aᵀy of the w-columns `cols` (indices into w; include 0 for the
  /// constant), layout index = j·|cols| + a.
  void assemble(const std::vector<int>& cols, Eigen::MatrixXd& ata, Eigen::VectorXd& aty) const;
};

/// Per-fold sums (their total is the full system).
struct FoldedOrientationSums {
  std::array<OrientationSums, kFolds> folds;
  OrientationSums total() const;
};

/// Accumulates the sums of every frame (features all d, in the frames' common
/// order). Throws InputError when frames disagree on features or bases.
/// Deterministic for any thread count.
FoldedOrientationSums accumulateOrientationSums(const std::vector<const TrainingFrame*>& frames, int blockSize,
                                                const RunContext& ctx);

/// Minimum-norm solution of ata·θ = aty (eigenvalues ≤ relThreshold·λ_max
/// dropped); *rank set when non-null.
Eigen::VectorXd solveMinimumNorm(const Eigen::MatrixXd& ata, const Eigen::VectorXd& aty, double relThreshold = 1e-12,
                                 int* rank = nullptr);

/// A fitted orientation model.
struct OrientationModel {
  std::vector<std::string> features;  ///< p names (w = (1, features…))
  std::vector<std::string> bases;     ///< nb names
  Eigen::MatrixXd theta;              ///< nb × (p + 1)
  double trainingPixels = 0.0;        ///< |Ω| summed over exemplars
  int rank = 0;                       ///< numerical rank of AᵀA

  /// Unit orientation (x right, y up) or (0, 0) where d̂ = 0, for p features and
  /// nb·2 basis values.
  void predict(const float* x, const float* b, float* out) const;
};

/// Fits on the feature columns `cols` (indices into the frames' features,
/// 0-based; the constant is added). Throws InputError when Ω is empty.
OrientationModel fitOrientationModel(const OrientationSums& sums, const std::vector<int>& cols,
                                     const std::vector<std::string>& featureNames,
                                     const std::vector<std::string>& basisNames);

}  // namespace plume::learn
