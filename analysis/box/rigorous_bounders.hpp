#pragma once
/// The box bounders of the verified method: for a box lo ≤ λ ≤ hi they return a lower bound
/// valid on the whole box and a rigorous upper bound at one point (solvers/branch_and_bound.hpp),
/// from the interval LDU enclosures of X(λ) = B·diag(λ)·K (solvers/interval_ldu.hpp).
///
///   DominanceBounder:  F(λ) = ε(λ), (21), where all leading minors are positive, −∞ elsewhere.
///   BetaBounder:       G(λ) = −β_required(λ), (33) (its minimum is the worst β), −∞ where ε ≤ 0
///                      or no S·T.  ζ over the box: for M = S⁻¹ in the interval matrix
///                      [M] = M_c ± R,  ζ⁻(M_c) − Lip·‖R‖_F ≤ ζ(M) ≤ ζ⁺(M_c) + Lip·‖R‖_F
///                      (Lip = ZetaSignal::lipschitz, ζ± the proven bounds of analysis/certificate/zeta.hpp,
///                      which include the time between samples): rigorous over the box and in t.
///   LyapunovBounder:   H(λ) = the margin of one Lyapunov test at the configured k_s, −∞ where no
///                      S·T exists: (46) φ = λ0 − ρ2²/(4λ_min(k_s)) with ρ2 = ‖M(λ)‖₂, or
///                      ψ = λ_min(W(λ)).  M and W are formed from the S⁻¹ and T enclosures by
///                      the point formulas (ntilde2_entries, lyapunov_derivative_entries of
///                      analysis/certificate/gain_conditions.hpp) in interval arithmetic; for the interval
///                      matrix C ± R (centre, entrywise radius) ‖C‖₂ − ‖R‖_F ≤ ‖M‖₂ ≤ ‖C‖₂ +
///                      ‖R‖_F and λ_min(C) − ‖R‖_F ≤ λ_min(W) ≤ λ_min(C) + ‖R‖_F (Weyl), the
///                      floating-point ‖C‖₂ and λ_min(C) with a relative allowance.
/// One instance per thread (each holds workspaces).

#include <vector>

#include <Eigen/Dense>

#include "analysis/certificate/zeta.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/interval.hpp"
#include "solvers/interval_ldu.hpp"

namespace sjacert {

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

/// The Lyapunov test a LyapunovBounder bounds.
enum class LyapunovMargin {
  Paper,  ///< (46): λ0 − ρ2²/(4 λ_min(k_s))
  W,      ///< λ_min(W)
};

class LyapunovBounder {
 public:
  /// A (n×n), γ and k_s (diagonal) in the state order of B and K.
  LyapunovBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const Eigen::MatrixXd& A, double gamma,
                  const Eigen::VectorXd& k_s, LyapunovMargin margin);
  void operator()(const double* lo, const double* hi, BoxBound& out);
  /// Rigorous enclosure of the margin over an enclosure whose pivots are positive.
  Interval margin_range(const LduBoxEnclosure& e);

 private:
  IntervalLdu ldu_;
  LyapunovMargin which_;
  int n_;
  std::vector<Interval> A_, ks_, ks1_, M_, W_;
  Interval gamma_, lambda0_, lambda_min_ks_;
  Eigen::MatrixXd C_;
};

}  // namespace sjacert
