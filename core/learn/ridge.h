#pragma once
/// Width and length regression: Bayesian linear regression as scikit-learn's
/// `BayesianRidge()` at its defaults (paper §7; spec learning.md §3.3),
/// computed from sufficient statistics.
///
/// Training rows are every pixel of every exemplar (no mask, no subsampling),
/// inputs the chosen standardised features, plus an intercept. The algorithm
/// (scikit-learn's, step by step):
///   1. centre X and y by their means;
///   2. X_cᵀX_c = V diag(e) Vᵀ (scikit-learn: thin SVD X_c = U S Vᵀ, e = S²;
///   the eigenvectors of
///      the centred Gram matrix are the same V and e — computed here from
///      accumulated double-precision sums, so rows never need to be held in
///      memory); α = 1/(var y + ε), λ = 1;
///   3. repeat ≤ 300 times: coef = V diag(1/(e + λ/α)) Vᵀ X_cᵀy_c; rmse = |y_c
///   − X_c coef|²
///      (from the sums); γ = Σ αe/(λ + αe); λ ← (γ + 2λ₁)/(|coef|² + 2λ₂);
///      α ← (n − γ + 2α₁)/(rmse + 2α₂); stop when iteration ≥ 1 and Σ|coef −
///      coef_prev| < 1e-3;
///   4. coef from the final α, λ; intercept = ȳ − x̄·coef.
/// α₁ = α₂ = λ₁ = λ₂ = 1e-6. Eigenvalues below 1e-12·max e (constant or exactly
/// collinear feature directions, whose centred sums are round-off) count as
/// exact zeros, as the zero singular values of an exact SVD would; a constant
/// feature therefore gets coefficient 0. Predictions are clipped to [I_min,
/// I_max], I_min = max(min target, 0.001), I_max = max(max target, I_min).
#include <string>
#include <vector>

#include <Eigen/Core>

namespace plume::learn {

/// Sums over rows of (x, y) with p inputs and q targets: n, Σx, Σy, Σxxᵀ, Σxyᵀ,
/// Σy² (per target).
struct RegressionSums {
  double n = 0.0;
  Eigen::VectorXd sx;   ///< p
  Eigen::VectorXd sy;   ///< q
  Eigen::MatrixXd sxx;  ///< p × p
  Eigen::MatrixXd sxy;  ///< p × q
  Eigen::VectorXd syy;  ///< q

  RegressionSums() = default;
  RegressionSums(int p, int q);
  int inputs() const { return int(sx.size()); }
  RegressionSums& operator+=(const RegressionSums& o);
  RegressionSums& operator-=(const RegressionSums& o);
  /// The sums of the input columns `cols` (target columns all kept).
  RegressionSums select(const std::vector<int>& cols) const;
};

struct BayesianRidgeSettings {
  int maxIterations = 300;  ///< n_iter (default 300)
  double tolerance = 1e-3;  ///< tol on Σ|Δcoef| (default 1e-3)
  double alpha1 = 1e-6, alpha2 = 1e-6, lambda1 = 1e-6,
         lambda2 = 1e-6;  ///< Gamma hyperpriors
};

/// A fitted linear model y = intercept + coef·x over named features, clipped.
struct LinearScalarModel {
  std::vector<std::string> features;  ///< input names, in coefficient order
  Eigen::VectorXd coef;               ///< one per feature
  double intercept = 0.0;
  double alpha = 0.0;   ///< noise precision
  double lambda = 0.0;  ///< weight precision
  int iterations = 0;
  double clipMin = 0.001;  ///< I_min
  double clipMax = 1.0;    ///< I_max

  /// Clipped prediction for a query of features.size() floats.
  double predict(const float* x) const;
  /// Unclipped prediction.
  double predictRaw(const float* x) const;
};

/// BayesianRidge on target column `target` of the sums (see the header
/// comment). Coefficients, intercept, α, λ and the iteration count are set;
/// features and the clip range are left to the caller. Requires n ≥ 1.
LinearScalarModel fitBayesianRidge(const RegressionSums& sums, int target, const BayesianRidgeSettings& settings = {});

/// Mean squared error of the unclipped model on rows summarised by `sums`
/// (target `target`), from the sums: (Σy² − 2 βᵀΣ[1 x]y + βᵀΣ[1 x][1 x]ᵀβ)/n
/// with β = (intercept, coef).
double sumsMeanSquaredError(const LinearScalarModel& m, const RegressionSums& sums, int target);

}  // namespace plume::learn
