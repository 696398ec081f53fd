#pragma once
/// The box bounders of the verified method: for a box lo ≤ λ ≤ hi they return a lower bound
/// valid on the whole box and a rigorous upper bound at one point (solvers/branch_and_bound.hpp),
/// from the interval LDU enclosures of X(λ) = B·diag(λ)·K (solvers/interval_ldu.hpp).
///
///   DominanceBounder:  F(λ) = ε(λ), (21), where all leading minors are positive, −∞ elsewhere.
///   BetaBounder:       G(λ) = −β_required(λ), (33) (its minimum is the worst β), −∞ where ε ≤ 0
///                      or no S·T.  ζ over the box: for M = S⁻¹ in the interval matrix
///                      [M] = M_c ± R,  ζ(M) ≤ ζ(M_c) + Lip·‖R‖_F  (Lip = ZetaSignal::lipschitz,
///                      analysis/zeta.hpp).  Rigorous over the parameter box; the time samples are
///                      what they are (sampled in time).
/// One instance per thread (each holds workspaces).

#include <Eigen/Dense>

#include "analysis/zeta.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/interval.hpp"
#include "solvers/interval_ldu.hpp"

namespace sjacert {

/// Relative allowance for the floating-point evaluation of ζ at the centre matrix (a max of
/// Euclidean norms of n-term products: relative error ≤ (n + 3)·2⁻⁵³ ≈ 1e-15 for n ≤ 6); three
/// orders of magnitude of headroom.
inline constexpr double kZetaRoundingAllowance = 1e-12;

class DominanceBounder {
 public:
  DominanceBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K);
  void operator()(const double* lo, const double* hi, BoxBound& out);
  /// The enclosure at one point (e.g. to name the failing condition of a counterexample).
  const LduBoxEnclosure& at_point(const Eigen::VectorXd& lambda);

 private:
  IntervalLdu ldu_;
  int m_;
};

class BetaBounder {
 public:
  /// `blocks` must outlive the bounder.
  BetaBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const ZetaBlocks& blocks, double gamma);
  void operator()(const double* lo, const double* hi, BoxBound& out);

 private:
  /// [lower, upper] of β_required given the S⁻¹ and ε enclosures (requires ε.lo > 0).
  Interval beta_range(const LduBoxEnclosure& e);

  IntervalLdu ldu_;
  ZetaEvaluator zeta_;
  Interval gamma_;
  Eigen::MatrixXd Mc_;
};

}  // namespace sjacert
