#pragma once
/// The trust-region maximum of a quadratic on a sphere, through its dual:
///     max_{‖e‖=R} ½eᵀHe + gᵀe = min_{μ>λ_max(H)} U(μ),  U(μ) = ½gᵀ(μI − H)⁻¹g + ½μR²
/// (S-lemma, strong duality; Boyd and Vandenberghe, Convex Optimization, App. B.1).  In the
/// eigenbasis of H = V diag(λ) Vᵀ, ĝ = Vᵀg, U(μ) = ½ Σ ĝ_i²/(μ − λ_i) + ½μR², and the minimiser
/// solves the secular equation φ(μ) = Σ ĝ_i²/(μ − λ_i)² = R².
///
/// Every μ > λ_max gives an upper bound U(μ) ≥ the max, so a caller that accepts "max < level"
/// from the returned value is right whatever the accuracy of the minimisation in μ: μ is
/// bisected (geometrically, in t = μ − λ_max) from above.  The hard case (ĝ has no component
/// along the top eigenvector, and φ(λ_max⁺) ≤ R²) has its infimum at μ → λ_max; it is taken at
/// t = 10⁻¹³·max(1, |λ_max|), where U exceeds the max by about ½tR² (a relative 10⁻¹³).
#include <Eigen/Core>

namespace sjacert {

/// Whether trust_region_max also forms a point on the sphere.
enum class TrustRegionOutput { Value, ValueAndPoint };

struct TrustRegionMax {
  /// U at the bisected μ: an upper bound on the max, equal to it up to the bisection's
  /// relative 10⁻¹⁵ in t (10⁻¹³ in the hard case).
  double value = 0.0;
  /// e(μ) = (μI − H)⁻¹g scaled to norm R (the maximiser, but in the hard case, where it misses
  /// the component along the top eigenvector); R times the top eigenvector when g = 0.
  /// Empty unless asked for.
  Eigen::VectorXd point;
};

/// max_{‖e‖=R} ½eᵀHe + gᵀe for H = V diag(eigenvalues) Vᵀ, eigenvalues in ascending order
/// (Eigen::SelfAdjointEigenSolver's), V orthogonal, R ≥ 0.  g = 0 or R = 0: ½λ_max R² exactly.
TrustRegionMax trust_region_max(const Eigen::VectorXd& eigenvalues, const Eigen::MatrixXd& eigenvectors,
                                const Eigen::VectorXd& g, double R,
                                TrustRegionOutput output = TrustRegionOutput::Value);

}  // namespace sjacert
