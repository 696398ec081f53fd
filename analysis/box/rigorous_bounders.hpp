#pragma once
/// The box bounders of the verified method: for a box lo ≤ λ ≤ hi they return a lower bound
/// valid on the whole box and a rigorous upper bound at one point (solvers/branch_and_bound.hpp),
/// from the interval LDU enclosures of X(λ) = B·diag(λ)·K (solvers/interval_ldu.hpp).
///
///   DominanceBounder:  F(λ) = ε(λ), (21), where all leading minors are positive, −∞ elsewhere.
///                      From the smooth pieces f_{i,s} of ε (IntervalLdu::dominance_pieces):
///                      monotone in λ_j when every piece not proven above
///                      BoxBound::relevant_below has a gradient enclosure of one sign in λ_j
///                      (the same sign for all); the influence of λ_j is its width times the
///                      largest such gradient; the upper bound is the smaller of ε at the centre
///                      and at the vertex the weakest piece's gradient points to.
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
///                      floating-point ‖C‖₂ and λ_min(C) with a relative allowance.  Where that
///                      bound is not above 0, the decision at 0 is also tried by Sylvester's
///                      criterion: M and W formed in the centred arithmetic of the enclosure
///                      (IntervalLdu::T_scalar, S_inv_scalar), and W ≻ 0, or
///                      4λ0λ_min(k_s)·I − M Mᵀ ≻ 0 for (46), proven by its leading minors
///                      (BoxBound::proved); for W those of the n×n Schur complement of its γI
///                      block, expanded (proven_by_minors).  Decision mode only.
/// One instance per thread (each holds workspaces).

#include <array>
#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "analysis/certificate/zeta.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/interval.hpp"
#include "solvers/interval_ldu.hpp"
#include "solvers/interval_ldu_affine.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

class DominanceBounder {
 public:
  DominanceBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K);
  void operator()(const double* lo, const double* hi, BoxBound& out);
  /// The enclosure at one point (e.g. to name the failing condition of a counterexample).
  const LduBoxEnclosure& at_point(const Eigen::VectorXd& lambda);
  const LduBoxEnclosure& at_point(const double* lambda);
  int m() const { return m_; }

 private:
  IntervalLdu ldu_;
  AffineLdu affine_;
  int m_;
  std::array<double, kMaxBranchDimension> vertex_{};
};

/// F(λ) = the smallest leading principal minor of X(λ), from the centred-form enclosures of the
/// minors (IntervalLdu): where a pivot cannot be decided the minors after it are not enclosed,
/// so the box's bound is −∞ (split further).  For scenarios with too many arrays for the exact
/// Cauchy–Binet vertex minimum (leading_minor_box_minimum, 2^m vertices).
class MinorBounder {
 public:
  MinorBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K);
  void operator()(const double* lo, const double* hi, BoxBound& out);
  /// A rigorous upper bound of F at the point x (the smallest enclosed minor's upper end).
  double upper_at(const double* x);

 private:
  IntervalLdu ldu_;
  int m_;
};

class BetaBounder {
 public:
  /// `blocks` must outlive the bounder.
  BetaBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const ZetaBlocks& blocks, double gamma);
  void operator()(const double* lo, const double* hi, BoxBound& out);
  /// A point that every later call also evaluates for its upper bound when it lies in the box
  /// (the vertex a descent found, analysis/box/vertex_descent.hpp), so that a counterexample
  /// there ends a decision at the first box and a minimisation starts from its value.
  void probe(const Eigen::VectorXd& x) { probe_ = x; }
  /// The point value for searches: the midpoint of the rigorous enclosure at x, −1e300 where the
  /// quantity is proven undefined (a failure), +1e300 where it cannot be decided.
  double point_value(const double* x);

 private:
  /// [lower, upper] of β_required given the S⁻¹ and ε enclosures (requires ε.lo > 0).
  Interval beta_range(const LduBoxEnclosure& e);
  /// A rigorous upper bound of −β_required at the point x.
  double upper_at(const double* x);

  IntervalLdu ldu_;
  ZetaEvaluator zeta_;
  Interval gamma_;
  Eigen::MatrixXd Mc_;
  Eigen::VectorXd probe_;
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
  /// A point that every later call also evaluates for its upper bound when it lies in the box
  /// (the vertex a descent found, analysis/box/vertex_descent.hpp), so that a counterexample
  /// there ends a decision at the first box and a minimisation starts from its value.
  void probe(const Eigen::VectorXd& x) { probe_ = x; }
  /// The point value for searches: the midpoint of the rigorous enclosure at x, −1e300 where the
  /// quantity is proven undefined (a failure), +1e300 where it cannot be decided.
  double point_value(const double* x);
  /// Rigorous enclosure of the margin over an enclosure whose pivots are positive.
  Interval margin_range(const LduBoxEnclosure& e);

 private:
  IntervalLdu ldu_;
  LyapunovMargin which_;
  int n_;
  std::vector<Interval> A_, ks_, ks1_, M_, W_;
  Interval gamma_, lambda0_, lambda_min_ks_;
  Eigen::MatrixXd C_;
  Eigen::VectorXd probe_;
  std::vector<CentredScalar> Mc_, Yc_, minors_;
  /// Proven on the box by the leading minors of W (W test) or of 4λ0λ_min(k_s)·I − M Mᵀ
  /// ((46): ρ2² < 4λ0λ_min(k_s)) in centred form; the minor that could not be decided steers the
  /// split (BoxBound::influence).
  bool proven_by_minors(const double* lo, const double* hi, BoxBound& out);
  /// A rigorous enclosure of the margin at the point x; [−∞, −∞] where the pivots fail, entire
  /// where they cannot be decided.
  Interval at(const double* x);
};

/// Copies of a bounder, one per worker of a branch and bound (bounders hold workspaces), and
/// their BoxBounder handles for branch_and_bound_minimize.  Copy after configuring (a probe is
/// copied too).
template <class Bounder>
struct BounderPool {
  std::vector<Bounder> copies;
  std::vector<BoxBounder> workers;
  BounderPool(const Bounder& bounder, int threads) : copies(static_cast<std::size_t>(resolve_threads(threads)), bounder) {
    for (Bounder& b : copies) workers.emplace_back(std::ref(b));
  }
};

}  // namespace sjacert
